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
  twiddle_.resize(n_ / 2);
  for (std::size_t k = 0; k < n_ / 2; ++k)
    twiddle_[k] = std::polar(1.0, -2.0 * std::numbers::pi * static_cast<double>(k) / static_cast<double>(n_));
}

void Fft::transform(std::vector<std::complex<double>>& a) const {
  for (std::size_t i = 0; i < n_; ++i)
    if (i < bitrev_[i]) std::swap(a[i], a[bitrev_[i]]);
  for (std::size_t len = 2; len <= n_; len <<= 1) {
    const std::size_t half = len / 2, step = n_ / len;
    for (std::size_t i = 0; i < n_; i += len) {
      for (std::size_t j = 0; j < half; ++j) {
        const std::complex<double> t = twiddle_[j * step] * a[i + j + half];
        a[i + j + half] = a[i + j] - t;
        a[i + j] += t;
      }
    }
  }
}

FrameAnalyser::FrameAnalyser(std::size_t size) : fft_(size), window_(size), buffer_(size) {
  double sum = 0.0;
  for (std::size_t i = 0; i < size; ++i) {
    window_[i] = 0.5 - 0.5 * std::cos(2.0 * std::numbers::pi * static_cast<double>(i) / static_cast<double>(size));
    sum += window_[i];
  }
  scale_ = 2.0 / sum;  // a sinusoid of amplitude A gives a peak of A * sum / 2
}

void FrameAnalyser::magnitudes(const std::vector<float>& signal, long long start, std::vector<float>& out) {
  const std::size_t n = fft_.size();
  const auto len = static_cast<long long>(signal.size());
  for (std::size_t i = 0; i < n; ++i) {
    const long long s = start + static_cast<long long>(i);
    const double x = (s >= 0 && s < len) ? signal[static_cast<std::size_t>(s)] : 0.0;
    buffer_[i] = {x * window_[i], 0.0};
  }
  fft_.transform(buffer_);
  out.resize(n / 2 + 1);
  for (std::size_t k = 0; k <= n / 2; ++k) out[k] = static_cast<float>(std::abs(buffer_[k]) * scale_);
}

}  // namespace gtr::compare::detail
