#include <gtest/gtest.h>

#include <cmath>

#include "gtr/synth/guitar_synth.h"

using namespace gtr;

namespace {

// Fundamental by autocorrelation peak with parabolic interpolation, over [lo, hi] Hz.
double estimate_hz(const std::vector<float>& x, double rate, double lo, double hi) {
  const std::size_t n = std::min<std::size_t>(x.size(), 16384);
  const auto min_lag = static_cast<std::size_t>(rate / hi), max_lag = static_cast<std::size_t>(rate / lo);
  std::vector<double> r(max_lag + 2, 0.0);
  for (std::size_t lag = min_lag - 1; lag <= max_lag + 1; ++lag)
    for (std::size_t i = 0; i + lag < n; ++i) r[lag] += static_cast<double>(x[i]) * x[i + lag];
  std::size_t best = min_lag;
  for (std::size_t lag = min_lag; lag <= max_lag; ++lag)
    if (r[lag] > r[best]) best = lag;
  const double a = r[best - 1], b = r[best], c = r[best + 1];
  const double shift = 0.5 * (a - c) / (a - 2 * b + c);
  return rate / (static_cast<double>(best) + shift);
}

}  // namespace

TEST(GuitarSynth, PlainStringSoundsNearItsPitch) {
  synth::SynthConfig config;
  std::vector<SoundEvent> events{{0.0, 5, 45, 0.8f, SoundKind::kPluck}};
  auto out = synth::render_offline(events, config, 1.0);
  // Skip the attack; measure the A2 (110 Hz) string.
  std::vector<float> tail(out.begin() + 4800, out.end());
  const double hz = estimate_hz(tail, config.sample_rate, 80, 160);
  EXPECT_NEAR(1200.0 * std::log2(hz / 110.0), 0.0, 15.0);
}

TEST(GuitarSynth, DeterministicAndFinite) {
  synth::SynthConfig config;
  std::vector<SoundEvent> events{{0.0, 1, 64, 0.8f, SoundKind::kPluck}, {0.1, 6, 40, 0.8f, SoundKind::kPluck},
                                 {0.5, 1, 64, 0.0f, SoundKind::kDamp}};
  auto a = synth::render_offline(events, config, 0.5);
  auto b = synth::render_offline(events, config, 0.5);
  EXPECT_EQ(a, b);
  for (float v : a) ASSERT_TRUE(std::isfinite(v));
}
