#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <numbers>

#include "fft.h"
#include "gtr/compare/metrics.h"
#include "png.h"

using namespace gtr::compare;

TEST(Metrics, OnsetAndPitchTolerancesAreInclusive) {
  const std::vector<TimedPitch> ref{{1.0, 2.0, 60}, {3.0, 4.0, 62}, {5.0, 6.0, 64}, {7.0, 8.0, 65}};
  // Exactly at 50 ms / 50 cents: matches (mir_eval compares with <=); just beyond: not.
  const std::vector<TimedPitch> est{{1.05, 2.0, 60}, {3.0, 4.0, 62.5}, {5.0501, 6.0, 64}, {7.0, 8.0, 65.51}};
  const auto pairs = match_notes(ref, est);
  ASSERT_EQ(pairs.size(), 2u);
  EXPECT_EQ(pairs[0], (std::pair<std::size_t, std::size_t>{0, 0}));
  EXPECT_EQ(pairs[1], (std::pair<std::size_t, std::size_t>{1, 1}));
}

TEST(Metrics, MatchingIsMaximumNotGreedy) {
  // A greedy nearest-first matcher pairs ref 1 with est 0 (10 ms) and leaves ref 0 alone; the
  // maximum matching pairs both.
  const std::vector<TimedPitch> ref{{0.00, 1, 60}, {0.04, 1, 60}};
  const std::vector<TimedPitch> est{{0.03, 1, 60}, {0.09, 1, 60}};
  EXPECT_EQ(match_notes(ref, est).size(), 2u);
  const Scores s = make_scores(2, 2, 2);
  EXPECT_DOUBLE_EQ(s.f1, 1.0);
}

TEST(Metrics, OneToOne) {
  const std::vector<TimedPitch> ref{{1.0, 2.0, 60}};
  const std::vector<TimedPitch> est{{1.0, 2.0, 60}, {1.01, 2.0, 60}};
  EXPECT_EQ(match_notes(ref, est).size(), 1u);
  const Scores s = make_scores(1, 1, 2);
  EXPECT_DOUBLE_EQ(s.precision, 0.5);
  EXPECT_DOUBLE_EQ(s.recall, 1.0);
  EXPECT_NEAR(s.f1, 2.0 / 3.0, 1e-12);
  EXPECT_DOUBLE_EQ(make_scores(0, 0, 0).f1, 0.0);
}

TEST(Metrics, OffsetsUseRatioOfDurationWithFloor) {
  MatchOptions o;
  o.use_offsets = true;
  // 1 s note: tolerance 0.2 s. 0.1 s note: tolerance max(0.05, 0.02) = 0.05 s.
  const std::vector<TimedPitch> ref{{0.0, 1.0, 60}, {2.0, 2.1, 60}};
  EXPECT_EQ(match_notes(ref, {{0.0, 1.19, 60}, {2.0, 2.149, 60}}, o).size(), 2u);
  EXPECT_EQ(match_notes(ref, {{0.0, 1.21, 60}, {2.0, 2.16, 60}}, o).size(), 0u);
}

TEST(Fft, MatchesNaiveDft) {
  const std::size_t n = 64;
  std::vector<std::complex<double>> x(n), y;
  for (std::size_t i = 0; i < n; ++i) x[i] = {std::sin(0.3 * i) + 0.1 * i, std::cos(1.7 * i)};
  y = x;
  detail::Fft(n).transform(y);
  for (std::size_t k = 0; k < n; ++k) {
    std::complex<double> sum = 0;
    for (std::size_t i = 0; i < n; ++i)
      sum += x[i] * std::polar(1.0, -2.0 * std::numbers::pi * static_cast<double>(k * i) / static_cast<double>(n));
    EXPECT_NEAR(std::abs(sum - y[k]), 0.0, 1e-9) << k;
  }
}

TEST(Fft, FrameMagnitudeIsSinusoidAmplitude) {
  const std::size_t n = 4096;
  const double rate = 48000.0, hz = 48000.0 * 100 / n;  // on a bin
  std::vector<float> sig(n);
  for (std::size_t i = 0; i < n; ++i) sig[i] = static_cast<float>(0.5 * std::sin(2 * std::numbers::pi * hz * i / rate));
  std::vector<float> mag;
  detail::FrameAnalyser(n).magnitudes(sig, 0, mag);
  EXPECT_NEAR(mag[100], 0.5, 0.01);
}

TEST(Fft, FrameMagnitudesMatchNaiveDftOfTheWindowedFrame) {
  // The real frame goes through a half-size complex transform: every bin, inside the signal and
  // across both of its ends (zero padded), must match the windowed DFT.
  const std::size_t n = 256;
  std::vector<float> sig(1000);
  for (std::size_t i = 0; i < sig.size(); ++i)
    sig[i] = static_cast<float>(0.4 * std::sin(0.37 * static_cast<double>(i)) +
                                0.2 * std::cos(0.05 * static_cast<double>(i * i % 997)));
  detail::FrameAnalyser frame(n);
  double sum = 0.0;
  std::vector<double> w(n);
  for (std::size_t i = 0; i < n; ++i)
    sum += w[i] = 0.5 - 0.5 * std::cos(2 * std::numbers::pi * static_cast<double>(i) / n);
  for (long long start : {-100LL, 0LL, 301LL, 900LL}) {
    std::vector<float> mag;
    frame.magnitudes(sig, start, mag);
    ASSERT_EQ(mag.size(), n / 2 + 1);
    for (std::size_t k = 0; k <= n / 2; ++k) {
      std::complex<double> acc = 0;
      for (std::size_t i = 0; i < n; ++i) {
        const long long s = start + static_cast<long long>(i);
        const double x = (s >= 0 && s < static_cast<long long>(sig.size())) ? sig[static_cast<std::size_t>(s)] : 0.0;
        acc +=
            x * w[i] * std::polar(1.0, -2.0 * std::numbers::pi * static_cast<double>(k * i) / static_cast<double>(n));
      }
      EXPECT_NEAR(mag[k], std::abs(acc) * 2.0 / sum, 1e-5) << "start " << start << " bin " << k;
    }
  }
}

TEST(Png, WellFormedStoredDeflate) {
  std::vector<std::uint8_t> rgb(3 * 2 * 2, 200);
  const std::string png = detail::encode_png_rgb(rgb, 2, 2);
  ASSERT_GT(png.size(), 8u);
  EXPECT_EQ(png.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8));
  EXPECT_NE(png.find("IHDR"), std::string::npos);
  EXPECT_NE(png.find("IDAT"), std::string::npos);
  EXPECT_EQ(png.substr(png.size() - 8, 4), "IEND");
  EXPECT_EQ(detail::base64("Man"), "TWFu");
  EXPECT_EQ(detail::base64("Ma"), "TWE=");
}
