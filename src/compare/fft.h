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
  void transform(std::complex<double>* data) const;

 private:
  std::size_t n_;
  std::vector<std::size_t> bitrev_;
  // Twiddles stage by stage, contiguous: for the stage of length `len`, e^{-2 pi i j / len},
  // j < len/2, from index len/2 - 1 (so the inner loop reads them in order).
  std::vector<std::complex<double>> twiddle_;
};

// Magnitude spectrum of one Hann-windowed frame of `signal` starting at sample `start` (zero
// outside the signal). Bins 0..n/2; scaled so that a sinusoid of amplitude A peaks near A.
// The real frame is packed into a complex one of half the size, transformed, and split.
class FrameAnalyser {
 public:
  explicit FrameAnalyser(std::size_t size);  // size: a power of two >= 4
  std::size_t size() const { return n_; }
  void magnitudes(const std::vector<float>& signal, long long start, std::vector<float>& out);

 private:
  std::size_t n_;
  Fft half_;
  std::vector<double> window_;
  std::vector<std::complex<double>> split_;  // e^{-2 pi i k / n}, k < n/2
  double scale_ = 1.0;
  std::vector<std::complex<double>> buffer_;
};

}  // namespace gtr::compare::detail
