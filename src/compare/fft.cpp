#include "fft.h"

#include <cmath>
#include <numbers>
#include <stdexcept>

namespace gtr::compare::detail {

Fft::Fft(std::size_t size) : n_(size) {
  if (size < 2 || (size & (size - 1)) != 0) throw std::invalid_argument("Fft: size must be a power of two");
  std::size_t bits = 0;
  while ((std::size_t{1} << bits) < n_) ++bits;
  bitrev_.resize(n_);
  for (std::size_t i = 0; i < n_; ++i) {
    std::size_t r = 0;
    for (std::size_t b = 0; b < bits; ++b)
      if (i & (std::size_t{1} << b)) r |= std::size_t{1} << (bits - 1 - b);
    bitrev_[i] = r;
  }
  twiddle_.resize(n_);
  for (std::size_t len = 2; len <= n_; len <<= 1)
    for (std::size_t j = 0; j < len / 2; ++j)
      twiddle_[len / 2 - 1 + j] =
          std::polar(1.0, -2.0 * std::numbers::pi * static_cast<double>(j) / static_cast<double>(len));
}

void Fft::transform(std::vector<std::complex<double>>& a) const {
  if (a.size() != n_) throw std::invalid_argument("Fft: data size differs from the transform's");
  transform(a.data());
}

void Fft::transform(std::complex<double>* a) const {
  for (std::size_t i = 0; i < n_; ++i)
    if (i < bitrev_[i]) std::swap(a[i], a[bitrev_[i]]);
  // Plain real arithmetic: std::complex's operator* checks for NaN and may call __muldc3.
  auto* d = reinterpret_cast<double*>(a);
  for (std::size_t len = 2; len <= n_; len <<= 1) {
    const std::size_t half = len / 2;
    const auto* w = reinterpret_cast<const double*>(twiddle_.data() + (half - 1));
    for (std::size_t i = 0; i < n_; i += len) {
      double* lo = d + 2 * i;
      double* hi = d + 2 * (i + half);
      for (std::size_t j = 0; j < half; ++j) {
        const double wr = w[2 * j], wi = w[2 * j + 1];
        const double xr = hi[2 * j], xi = hi[2 * j + 1];
        const double tr = wr * xr - wi * xi, ti = wr * xi + wi * xr;
        hi[2 * j] = lo[2 * j] - tr;
        hi[2 * j + 1] = lo[2 * j + 1] - ti;
        lo[2 * j] += tr;
        lo[2 * j + 1] += ti;
      }
    }
  }
}

FrameAnalyser::FrameAnalyser(std::size_t size)
    : n_(size), half_(size >= 4 ? size / 2 : 2), window_(size), split_(size / 2), buffer_(size / 2) {
  if (size < 4 || (size & (size - 1)) != 0)
    throw std::invalid_argument("FrameAnalyser: size must be a power of two >= 4");
  double sum = 0.0;
  for (std::size_t i = 0; i < size; ++i) {
    window_[i] = 0.5 - 0.5 * std::cos(2.0 * std::numbers::pi * static_cast<double>(i) / static_cast<double>(size));
    sum += window_[i];
  }
  scale_ = 2.0 / sum;  // a sinusoid of amplitude A gives a peak of A * sum / 2
  for (std::size_t k = 0; k < size / 2; ++k)
    split_[k] = std::polar(1.0, -2.0 * std::numbers::pi * static_cast<double>(k) / static_cast<double>(size));
}

void FrameAnalyser::magnitudes(const std::vector<float>& signal, long long start, std::vector<float>& out) {
  const std::size_t n = n_, m = n / 2;
  const auto len = static_cast<long long>(signal.size());
  auto sample = [&](std::size_t i) {
    const long long s = start + static_cast<long long>(i);
    return (s >= 0 && s < len) ? signal[static_cast<std::size_t>(s)] * window_[i] : 0.0;
  };
  if (start >= 0 && start + static_cast<long long>(n) <= len) {
    const float* x = signal.data() + start;
    for (std::size_t i = 0; i < m; ++i) buffer_[i] = {x[2 * i] * window_[2 * i], x[2 * i + 1] * window_[2 * i + 1]};
  } else {
    for (std::size_t i = 0; i < m; ++i) buffer_[i] = {sample(2 * i), sample(2 * i + 1)};
  }
  half_.transform(buffer_.data());
  // Z = FFT(even + i odd): X[k] = E[k] + w^k O[k], E[k] = (Z[k] + conj Z[m-k]) / 2,
  // O[k] = (Z[k] - conj Z[m-k]) / 2i.
  out.resize(m + 1);
  const auto* z = reinterpret_cast<const double*>(buffer_.data());
  const auto* w = reinterpret_cast<const double*>(split_.data());
  out[0] = static_cast<float>(std::abs(z[0] + z[1]) * scale_);
  out[m] = static_cast<float>(std::abs(z[0] - z[1]) * scale_);
  for (std::size_t k = 1; k < m; ++k) {
    const double ar = z[2 * k], ai = z[2 * k + 1], br = z[2 * (m - k)], bi = -z[2 * (m - k) + 1];
    const double er = 0.5 * (ar + br), ei = 0.5 * (ai + bi);
    // (a - b) / 2i = (ai - bi) / 2 - i (ar - br) / 2
    const double orr = 0.5 * (ai - bi), oi = -0.5 * (ar - br);
    const double wr = w[2 * k], wi = w[2 * k + 1];
    const double xr = er + wr * orr - wi * oi, xi = ei + wr * oi + wi * orr;
    out[k] = static_cast<float>(std::sqrt(xr * xr + xi * xi) * scale_);
  }
}

}  // namespace gtr::compare::detail
