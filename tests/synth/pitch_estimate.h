// Pitch and level measurements for the synth's tests and benchmarks (header-only, no dependencies).
// Two estimators of the fundamental, independent of the synth's own tuning math:
//   yin_hz:         YIN's cumulative-mean-normalised difference function, first dip under a
//                   threshold, parabolic interpolation of the lag (de Cheveigné & Kawahara 2002);
//   fundamental_hz: refines a rough estimate to the peak of the Hann-windowed spectrum (DTFT
//                   magnitude maximised by golden-section search within +-50 cents).
#pragma once

#include <cmath>
#include <cstddef>
#include <numbers>
#include <vector>

namespace gtr::synth_test {

inline double cents(double measured_hz, double expected_hz) { return 1200.0 * std::log2(measured_hz / expected_hz); }
inline double midi_hz(int pitch) { return 440.0 * std::pow(2.0, (pitch - 69) / 12.0); }

// Period search within [lo_hz, hi_hz] over a window of `n` samples of x (needs n + rate/lo_hz samples).
inline double yin_hz(const float* x, std::size_t n, double rate, double lo_hz, double hi_hz, double threshold = 0.1) {
  const auto min_lag = static_cast<std::size_t>(std::floor(rate / hi_hz));
  const auto max_lag = static_cast<std::size_t>(std::ceil(rate / lo_hz));
  std::vector<double> d(max_lag + 2, 0.0), cmnd(max_lag + 2, 1.0);
  for (std::size_t lag = 1; lag <= max_lag + 1; ++lag) {
    double s = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      const double diff = static_cast<double>(x[i]) - x[i + lag];
      s += diff * diff;
    }
    d[lag] = s;
  }
  double running = 0.0;
  for (std::size_t lag = 1; lag <= max_lag + 1; ++lag) {
    running += d[lag];
    cmnd[lag] = running > 0.0 ? d[lag] * static_cast<double>(lag) / running : 1.0;
  }
  std::size_t best = 0;
  for (std::size_t lag = std::max<std::size_t>(min_lag, 2); lag <= max_lag; ++lag) {
    if (cmnd[lag] < threshold) {
      while (lag + 1 <= max_lag && cmnd[lag + 1] < cmnd[lag]) ++lag;
      best = lag;
      break;
    }
  }
  if (best == 0) {  // no dip under the threshold: the global minimum
    best = std::max<std::size_t>(min_lag, 2);
    for (std::size_t lag = best; lag <= max_lag; ++lag)
      if (cmnd[lag] < cmnd[best]) best = lag;
  }
  const double a = cmnd[best - 1], b = cmnd[best], c = cmnd[best + 1];
  const double den = a - 2.0 * b + c;
  const double shift = den != 0.0 ? 0.5 * (a - c) / den : 0.0;
  return rate / (static_cast<double>(best) + shift);
}

// |DTFT| of the Hann-windowed x at f_hz.
inline double windowed_magnitude(const std::vector<double>& windowed, double rate, double f_hz) {
  const double w = 2.0 * std::numbers::pi * f_hz / rate;
  double re = 0.0, im = 0.0;
  double c = 1.0, s = 0.0;
  const double cw = std::cos(w), sw = std::sin(w);
  for (std::size_t i = 0; i < windowed.size(); ++i) {
    re += windowed[i] * c;
    im -= windowed[i] * s;
    const double nc = c * cw - s * sw;
    s = s * cw + c * sw;
    c = nc;
    if ((i & 4095) == 4095) {  // keep the rotation on the unit circle
      const double k = 1.0 / std::hypot(c, s);
      c *= k;
      s *= k;
    }
  }
  return std::hypot(re, im);
}

// The fundamental's frequency near `rough_hz`, from n samples of x.
inline double fundamental_hz(const float* x, std::size_t n, double rate, double rough_hz) {
  std::vector<double> windowed(n);
  for (std::size_t i = 0; i < n; ++i)
    windowed[i] =
        x[i] * (0.5 - 0.5 * std::cos(2.0 * std::numbers::pi * static_cast<double>(i) / static_cast<double>(n - 1)));
  double lo = rough_hz * std::pow(2.0, -50.0 / 1200.0), hi = rough_hz * std::pow(2.0, 50.0 / 1200.0);
  const double g = (std::sqrt(5.0) - 1.0) / 2.0;
  double x1 = hi - g * (hi - lo), x2 = lo + g * (hi - lo);
  double f1 = windowed_magnitude(windowed, rate, x1), f2 = windowed_magnitude(windowed, rate, x2);
  for (int it = 0; it < 32; ++it) {
    if (f1 < f2) {
      lo = x1;
      x1 = x2;
      f1 = f2;
      x2 = lo + g * (hi - lo);
      f2 = windowed_magnitude(windowed, rate, x2);
    } else {
      hi = x2;
      x2 = x1;
      f2 = f1;
      x1 = hi - g * (hi - lo);
      f1 = windowed_magnitude(windowed, rate, x1);
    }
  }
  return 0.5 * (lo + hi);
}

// RMS of x[begin, begin + n).
inline double rms(const std::vector<float>& x, std::size_t begin, std::size_t n) {
  double s = 0.0;
  for (std::size_t i = begin; i < begin + n && i < x.size(); ++i) s += static_cast<double>(x[i]) * x[i];
  return std::sqrt(s / static_cast<double>(n));
}

inline double db(double ratio) { return 20.0 * std::log10(ratio); }

}  // namespace gtr::synth_test
