// A small iterative radix-2 FFT for the analysis frames (sizes are powers of two). Plain class, any
// thread; one instance per thread because it keeps its scratch buffers.
#pragma once

#include <complex>
#include <cstddef>
#include <vector>

namespace gtr::compare::detail {

class Fft {
 public:
  explicit Fft(std::size_t size);  // size: a power of two >= 2
  std::size_t size() const { return n_; }
  // In place, forward (e^{-i...}), unscaled.
  void transform(std::vector<std::complex<double>>& data) const;

 private:
  std::size_t n_;
  std::vector<std::size_t> bitrev_;
  std::vector<std::complex<double>> twiddle_;  // e^{-2 pi i k / n}, k < n/2
};

// Magnitude spectrum of one Hann-windowed frame of `signal` starting at sample `start` (zero
// outside the signal). Bins 0..n/2; scaled so that a sinusoid of amplitude A peaks near A.
class FrameAnalyser {
 public:
  explicit FrameAnalyser(std::size_t size);
  std::size_t size() const { return fft_.size(); }
  void magnitudes(const std::vector<float>& signal, long long start, std::vector<float>& out);

 private:
  Fft fft_;
  std::vector<double> window_;
  double scale_ = 1.0;
  std::vector<std::complex<double>> buffer_;
};

}  // namespace gtr::compare::detail
