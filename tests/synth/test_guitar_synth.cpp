#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <span>
#include <stdexcept>
#include <string>

#include "gtr/synth/guitar_synth.h"
#include "pitch_estimate.h"

using namespace gtr;
using namespace gtr::synth_test;

namespace {

std::vector<float> render(const std::vector<SoundEvent>& events, const synth::SynthConfig& config, double tail_s) {
  return synth::render_offline(events, config, tail_s);
}

SoundEvent pluck(double t, int string, int pitch, float velocity = 0.8f) {
  return {t, string, pitch, velocity, SoundKind::kPluck};
}

// RMS per `window_s` from `from_s` to `to_s`.
std::vector<double> envelope(const std::vector<float>& x, double rate, double from_s, double to_s, double window_s) {
  std::vector<double> out;
  const auto w = static_cast<std::size_t>(window_s * rate);
  for (double t = from_s; t + window_s <= to_s + 1e-9; t += window_s)
    out.push_back(rms(x, static_cast<std::size_t>(t * rate), w));
  return out;
}

// Decay rate in dB per second: least-squares slope of the 50 ms RMS envelope (in dB) over [from, to].
double decay_db_per_s(const std::vector<float>& x, double rate, double from_s, double to_s) {
  const auto env = envelope(x, rate, from_s, to_s, 0.05);
  double st = 0, sy = 0, stt = 0, sty = 0;
  const auto n = static_cast<double>(env.size());
  for (std::size_t i = 0; i < env.size(); ++i) {
    const double t = from_s + 0.05 * static_cast<double>(i), y = db(env[i]);
    st += t;
    sy += y;
    stt += t * t;
    sty += t * y;
  }
  return -(n * sty - st * sy) / (n * stt - st * st);
}

double max_step(const std::vector<float>& x, std::size_t begin, std::size_t end) {
  double m = 0.0;
  for (std::size_t i = std::max<std::size_t>(begin, 1); i < end && i < x.size(); ++i)
    m = std::max(m, static_cast<double>(std::fabs(x[i] - x[i - 1])));
  return m;
}

struct PitchCase {
  double rate;
  synth::StringSet strings;
};

class PitchTest : public ::testing::TestWithParam<PitchCase> {};

}  // namespace

// Every string at every fret up to 22 (the classical guitar's 20 and the electric's 22), measured by
// YIN and refined to the spectral peak of the fundamental: within 1 cent.
TEST_P(PitchTest, EveryStringAndFretWithinOneCent) {
  const PitchCase pc = GetParam();
  synth::SynthConfig config;
  config.sample_rate = pc.rate;
  config.strings = pc.strings;
  const Tuning tuning;
  constexpr int kFrets = 22;
  double worst = 0.0, worst_yin = 0.0;
  std::string table = "string | cents at fret 0.." + std::to_string(kFrets) + "\n";
  for (int s = 1; s <= kStrings; ++s) {
    char row[32];
    std::snprintf(row, sizeof row, "%6d |", s);
    table += row;
    for (int fret = 0; fret <= kFrets; ++fret) {
      const int pitch = tuning.open(s) + fret;
      const double expected = midi_hz(pitch);
      const auto x = render({pluck(0.0, s, pitch)}, config, 1.15);
      const auto begin = static_cast<std::size_t>(0.1 * pc.rate);
      const auto n = static_cast<std::size_t>(1.0 * pc.rate);
      const double yin = yin_hz(x.data() + begin, 4096, pc.rate, expected / 1.5, expected * 1.5);
      const double hz = fundamental_hz(x.data() + begin, n, pc.rate, yin);
      const double c = cents(hz, expected);
      worst = std::max(worst, std::fabs(c));
      worst_yin = std::max(worst_yin, std::fabs(cents(yin, expected)));
      EXPECT_LE(std::fabs(c), 1.0) << "string " << s << " fret " << fret << ": " << hz << " Hz for " << expected;
      std::snprintf(row, sizeof row, " %+.3f", c);
      table += row;
    }
    table += "\n";
  }
  std::printf("%s at %.0f Hz:\n%smax |error| %.3f cents (YIN alone: %.2f cents)\n",
              pc.strings == synth::StringSet::kNylon ? "nylon" : "steel", pc.rate, table.c_str(), worst, worst_yin);
  RecordProperty("max_abs_cents", std::to_string(worst));
  EXPECT_LE(worst_yin, 5.0);  // the coarse estimator agrees too
}

INSTANTIATE_TEST_SUITE_P(Rates, PitchTest,
                         ::testing::Values(PitchCase{44100.0, synth::StringSet::kNylon},
                                           PitchCase{48000.0, synth::StringSet::kNylon},
                                           PitchCase{44100.0, synth::StringSet::kSteel},
                                           PitchCase{48000.0, synth::StringSet::kSteel}),
                         [](const ::testing::TestParamInfo<PitchCase>& p) {
                           return std::string(p.param.strings == synth::StringSet::kNylon ? "Nylon" : "Steel") +
                                  std::to_string(static_cast<int>(p.param.rate));
                         });

TEST(GuitarSynth, DecayFallsMonotonically) {
  synth::SynthConfig config;
  for (int s : {1, 3, 6}) {
    for (int fret : {0, 7, 15}) {
      const int pitch = Tuning{}.open(s) + fret;
      const auto x = render({pluck(0.0, s, pitch)}, config, 2.1);
      const auto env = envelope(x, config.sample_rate, 0.1, 2.1, 0.05);
      for (std::size_t i = 1; i < env.size(); ++i)
        ASSERT_LT(env[i], env[i - 1]) << "string " << s << " fret " << fret << " window " << i;
    }
  }
}

TEST(GuitarSynth, HigherNotesFadeFaster) {
  for (synth::StringSet set : {synth::StringSet::kNylon, synth::StringSet::kSteel}) {
    synth::SynthConfig config;
    config.strings = set;
    auto rate_of = [&](int s, int fret) {
      const auto x = render({pluck(0.0, s, Tuning{}.open(s) + fret)}, config, 1.3);
      return decay_db_per_s(x, config.sample_rate, 0.2, 1.2);
    };
    const double low_e = rate_of(6, 0), high_e = rate_of(1, 0), high_e12 = rate_of(1, 12);
    EXPECT_GT(high_e, low_e) << "string 1 open should fade faster than string 6 open";
    EXPECT_GT(high_e12, high_e) << "fret 12 fades faster than the open string";
    for (int s = 2; s <= 6; ++s) EXPECT_GT(rate_of(s, 12), rate_of(s, 0)) << "string " << s;
    // Nylon's high E rings a few seconds: between 10 and 40 dB/s at the start.
    if (set == synth::StringSet::kNylon) {
      EXPECT_GT(high_e, 10.0);
      EXPECT_LT(high_e, 40.0);
    }
  }
}

TEST(GuitarSynth, SteelRingsLongerThanNylon) {
  synth::SynthConfig nylon, steel;
  steel.strings = synth::StringSet::kSteel;
  const auto a = render({pluck(0.0, 2, 59)}, nylon, 1.3), b = render({pluck(0.0, 2, 59)}, steel, 1.3);
  EXPECT_LT(decay_db_per_s(b, 48000.0, 0.2, 1.2), decay_db_per_s(a, 48000.0, 0.2, 1.2));
}

TEST(GuitarSynth, DampingStopsTheNoteWithoutAClick) {
  synth::SynthConfig config;
  const double rate = config.sample_rate;
  for (int s : {1, 4, 6}) {
    const int pitch = Tuning{}.open(s) + 2;
    const auto x = render({pluck(0.0, s, pitch, 1.0f), {0.5, s, pitch, 0.0f, SoundKind::kDamp}}, config, 0.5);
    const double before = rms(x, static_cast<std::size_t>(0.49 * rate), static_cast<std::size_t>(0.01 * rate));
    const double after = rms(x, static_cast<std::size_t>(0.6 * rate), static_cast<std::size_t>(0.01 * rate));
    EXPECT_LT(db(after / before), -40.0) << "string " << s;
    // No step larger than the note's own sample-to-sample steps just before the damp.
    const auto at = static_cast<std::size_t>(0.5 * rate);
    EXPECT_LE(max_step(x, at, at + 2000), max_step(x, at - 2000, at) * 1.01) << "string " << s;
  }
}

TEST(GuitarSynth, NewPluckEndsThePreviousNoteWithACrossfade) {
  synth::SynthConfig config;
  config.body = false;  // the strings alone (the body is a linear filter after them and rings on a little)
  const double rate = config.sample_rate;
  // A silent re-pluck: whatever comes after it is the old note's fade-out alone.
  const auto x = render({pluck(0.0, 6, 40, 1.0f), pluck(0.5, 6, 47, 0.0f)}, config, 0.5);
  const auto at = static_cast<std::size_t>(0.5 * rate);
  EXPECT_LE(max_step(x, at, at + 2000), max_step(x, at - 2000, at) * 1.01);
  const double before = rms(x, at - 480, 480);
  const double after = rms(x, at + static_cast<std::size_t>(0.01 * rate), 480);  // 10 ms later
  EXPECT_LT(db(after / before), -60.0);
  EXPECT_GT(db(rms(x, at + 48, 48) / before), -12.0);  // ... and not cut off at once
  // The other strings ring on untouched: after the fade, string 1 alone remains, sample for sample.
  const auto both = render({pluck(0.0, 1, 64, 1.0f), pluck(0.0, 6, 40, 1.0f), pluck(0.5, 6, 47, 0.0f)}, config, 0.5);
  const auto alone = render({pluck(0.0, 1, 64, 1.0f)}, config, 1.0);
  double worst = 0.0;
  for (std::size_t i = at + 480; i < at + 4800; ++i)
    worst = std::max(worst, static_cast<double>(std::fabs(both[i] - alone[i])));
  EXPECT_LT(worst, 1e-6);
  // With the body on, still no click.
  config.body = true;
  const auto y = render({pluck(0.0, 6, 40, 1.0f), pluck(0.5, 6, 47, 0.0f)}, config, 0.5);
  EXPECT_LE(max_step(y, at, at + 2000), max_step(y, at - 2000, at) * 1.01);
}

TEST(GuitarSynth, MutedStringIsAShortThud) {
  synth::SynthConfig config;
  const double rate = config.sample_rate;
  const auto muted = render({{0.0, 5, 48, 0.9f, SoundKind::kMute}}, config, 0.5);
  const auto open = render({pluck(0.0, 5, 48, 0.9f)}, config, 0.5);
  const auto w = static_cast<std::size_t>(0.01 * rate);
  const auto late = static_cast<std::size_t>(0.15 * rate);
  const double muted_start = rms(muted, 0, w), open_start = rms(open, 0, w);
  EXPECT_LT(db(rms(muted, late, w) / muted_start), -40.0);
  EXPECT_GT(db(rms(open, late, w) / open_start), -15.0);
  EXPECT_LT(muted_start, open_start);
  EXPECT_GT(muted_start, 0.0);  // it does sound, as a thud
}

TEST(GuitarSynth, LouderPlucksAndNailsAreBrighter) {
  // Brightness proxy: RMS of the first difference over RMS of the signal (rises with the centroid).
  auto brightness = [](const std::vector<float>& x) {
    double d = 0, s = 0;
    for (std::size_t i = 1; i < 4800; ++i) {
      d += (x[i] - x[i - 1]) * (x[i] - x[i - 1]);
      s += x[i] * x[i];
    }
    return std::sqrt(d / s);
  };
  synth::SynthConfig finger, nail;
  nail.attack = synth::Attack::kNail;
  const auto soft = render({pluck(0.0, 3, 57, 0.3f)}, finger, 0.2),
             loud = render({pluck(0.0, 3, 57, 1.0f)}, finger, 0.2);
  const auto loud_nail = render({pluck(0.0, 3, 57, 1.0f)}, nail, 0.2);
  EXPECT_GT(brightness(loud), 1.2 * brightness(soft));
  EXPECT_GT(brightness(loud_nail), 1.2 * brightness(loud));
  EXPECT_GT(rms(loud, 0, 4800), 2.0 * rms(soft, 0, 4800));
}

TEST(GuitarSynth, PluckPositionCombRemovesHarmonics) {
  // Plucked at the middle of the open string, the even harmonics vanish (a node at the pluck point).
  synth::SynthConfig middle, near_bridge;
  middle.pluck_from_bridge_mm = middle.scale_length_mm / 2.0;
  near_bridge.pluck_from_bridge_mm = 60.0;
  middle.body = near_bridge.body = false;
  auto second_over_first = [](const std::vector<float>& x) {
    std::vector<double> win(24000);
    for (std::size_t i = 0; i < win.size(); ++i)
      win[i] = x[2400 + i] * (0.5 - 0.5 * std::cos(2.0 * std::numbers::pi * static_cast<double>(i) / 23999.0));
    const double f0 = midi_hz(45);
    return windowed_magnitude(win, 48000.0, 2.0 * f0) / windowed_magnitude(win, 48000.0, f0);
  };
  const double mid = second_over_first(render({pluck(0.0, 5, 45)}, middle, 0.6));
  const double bridge = second_over_first(render({pluck(0.0, 5, 45)}, near_bridge, 0.6));
  EXPECT_LT(db(mid / bridge), -20.0);
}

TEST(GuitarSynth, SixStringChordAtFullVelocityDoesNotClip) {
  const std::vector<int> chord{64, 59, 56, 52, 47, 40};  // E major, strings 1..6
  for (double rate : {44100.0, 48000.0})
    for (synth::StringSet set : {synth::StringSet::kNylon, synth::StringSet::kSteel})
      for (synth::Attack attack : {synth::Attack::kFinger, synth::Attack::kNail})
        for (double strum_s : {0.0, 0.012}) {
          synth::SynthConfig config;
          config.sample_rate = rate;
          config.strings = set;
          config.attack = attack;
          std::vector<SoundEvent> events;
          for (int s = 6; s >= 1; --s)
            events.push_back(pluck(strum_s * (6 - s), s, chord[static_cast<std::size_t>(s - 1)], 1.0f));
          const auto x = render(events, config, 1.0);
          float peak = 0.0f;
          for (float v : x) peak = std::max(peak, std::fabs(v));
          // Below the limiter's knee (0.9): the headroom alone keeps it clean.
          EXPECT_LT(peak, 0.9f) << rate << " Hz strum " << strum_s;
          EXPECT_GT(peak, 0.2f);
        }
}

TEST(GuitarSynth, LimiterKeepsEverySampleInsideUnity) {
  synth::SynthConfig config;
  config.gain = 3.0f;  // far too loud on purpose
  std::vector<SoundEvent> events;
  for (int s = 1; s <= 6; ++s) events.push_back(pluck(0.0, s, Tuning{}.open(s), 1.0f));
  const auto x = render(events, config, 0.5);
  float peak = 0.0f;
  for (float v : x) peak = std::max(peak, std::fabs(v));
  EXPECT_LT(peak, 1.0f);
  EXPECT_GT(peak, 0.9f);
}

TEST(GuitarSynth, NoNaNWhateverTheEvents) {
  std::mt19937 rng(1234);
  std::uniform_real_distribution<double> time(0.0, 3.0);
  std::uniform_int_distribution<int> string(0, 7), pitch(0, 127), kind(0, 2);
  std::uniform_real_distribution<float> velocity(-0.5f, 1.5f);
  std::vector<SoundEvent> events;
  for (int i = 0; i < 600; ++i)
    events.push_back({time(rng), string(rng), pitch(rng), velocity(rng), static_cast<SoundKind>(kind(rng))});
  for (double rate : {8000.0, 44100.0, 96000.0}) {
    synth::SynthConfig config;
    config.sample_rate = rate;
    const auto x = render(events, config, 1.0);
    for (float v : x) {
      ASSERT_TRUE(std::isfinite(v));
      ASSERT_LT(std::fabs(v), 1.0f);
    }
  }
}

TEST(GuitarSynth, SilentVoicesSwitchOff) {
  synth::SynthConfig config;
  synth::GuitarSynth g(config);
  std::vector<float> buf(48000);
  g.handle({0.0, 1, 88, 1.0f, SoundKind::kMute});
  EXPECT_EQ(g.active_voices(), 1);
  g.process(buf.data(), buf.size());  // a muted thud is gone well within a second
  EXPECT_EQ(g.active_voices(), 0);
}

TEST(GuitarSynth, DeterministicWhateverTheBlockSize) {
  synth::SynthConfig config;
  std::vector<SoundEvent> events{pluck(0.0, 1, 64),
                                 pluck(0.1, 6, 40),
                                 {0.5, 1, 64, 0.0f, SoundKind::kDamp},
                                 {0.61, 3, 57, 0.7f, SoundKind::kMute},
                                 pluck(0.7, 6, 45, 1.0f)};
  const auto a = synth::render_offline(events, config, 1.5, 256);
  EXPECT_EQ(a, synth::render_offline(events, config, 1.5, 256));
  EXPECT_EQ(a, synth::render_offline(events, config, 1.5, 1));
  EXPECT_EQ(a, synth::render_offline(events, config, 1.5, 97));
  EXPECT_EQ(a, synth::render_offline(events, config, 1.5, 5000));
  config.seed = 42;
  EXPECT_NE(a, synth::render_offline(events, config, 1.5, 256));
}

// render_offline_stream hands over the very samples render_offline returns, whatever the block size
// (smaller than, dividing, not dividing, larger than a chunk) and however the piece ends in a chunk.
TEST(GuitarSynth, StreamedRenderIsTheInMemoryRenderBitForBit) {
  synth::SynthConfig config;
  std::vector<SoundEvent> events{pluck(0.0, 1, 64),
                                 pluck(0.1, 6, 40),
                                 {0.5, 1, 64, 0.0f, SoundKind::kDamp},
                                 {0.61, 3, 57, 0.7f, SoundKind::kMute},
                                 pluck(0.7, 6, 45, 1.0f),
                                 pluck(1.2, 2, 59)};
  for (double tail : {1.5, 0.0}) {
    for (std::size_t block :
         {std::size_t{256}, std::size_t{1}, std::size_t{97}, std::size_t{5000}, std::size_t{40000}}) {
      SCOPED_TRACE("tail " + std::to_string(tail) + " block " + std::to_string(block));
      const auto whole = synth::render_offline(events, config, tail, block);
      std::vector<float> streamed;
      std::size_t chunks = 0, largest = 0;
      const std::size_t frames = synth::render_offline_stream(
          events, config,
          [&](std::span<const float> c) {
            ++chunks;
            largest = std::max(largest, c.size());
            streamed.insert(streamed.end(), c.begin(), c.end());
          },
          tail, block);
      EXPECT_EQ(frames, whole.size());
      EXPECT_EQ(frames, synth::offline_frames(events, config, tail));
      EXPECT_EQ(streamed, whole);
      // Bounded chunks: a whole number of blocks near kOfflineChunkFrames, never the whole piece.
      EXPECT_LE(largest, std::max(block, synth::kOfflineChunkFrames));
      EXPECT_GT(chunks, 1u);
    }
  }
}

// The events handed over a stretch at a time (as the performance stream's windows come, each
// promising nothing later before its horizon): the same samples and the same chunks as one render
// of them all, whatever the stretches, including stretches with no events and horizons inside a block.
TEST(GuitarSynth, EventsAddedAStretchAtATimeRenderTheSameSamplesAndChunks) {
  synth::SynthConfig config;
  std::vector<SoundEvent> events;
  for (int k = 0; k < 40; ++k) {
    events.push_back(pluck(0.05 * k * k / 4.0, 1 + k % 6, 40 + (k * 7) % 30));
    if (k % 3 == 0) events.push_back({0.05 * k * k / 4.0 + 0.04, 1 + k % 6, 40, 0.0f, SoundKind::kDamp});
  }
  std::stable_sort(events.begin(), events.end(),
                   [](const SoundEvent& a, const SoundEvent& b) { return a.time_s < b.time_s; });
  for (std::size_t block : {std::size_t{256}, std::size_t{97}}) {
    std::vector<std::vector<float>> whole;
    synth::render_offline_stream(
        events, config, [&](std::span<const float> c) { whole.emplace_back(c.begin(), c.end()); }, 2.0, block);
    for (double stretch : {0.013, 0.7, 5.0}) {
      SCOPED_TRACE("block " + std::to_string(block) + " stretch " + std::to_string(stretch));
      std::vector<std::vector<float>> parts;
      synth::OfflineRenderer r(
          config, [&](std::span<const float> c) { parts.emplace_back(c.begin(), c.end()); }, 2.0, block);
      std::size_t next = 0;
      for (double until = stretch; next < events.size(); until += stretch) {
        const std::size_t begin = next;
        while (next < events.size() && events[next].time_s < until) ++next;
        r.add(std::span<const SoundEvent>(events).subspan(begin, next - begin), until);
      }
      EXPECT_EQ(r.finish(), synth::offline_frames(events, config, 2.0));
      EXPECT_EQ(parts, whole);
    }
  }
}

TEST(GuitarSynth, EventsAddedBeforeTheRenderersHorizonAreRefused) {
  synth::OfflineRenderer r(synth::SynthConfig{}, [](std::span<const float>) {});
  const std::vector<SoundEvent> first{pluck(0.0, 1, 64), pluck(0.5, 2, 59)}, late{pluck(0.9, 3, 55)};
  r.add(first, 1.0);
  EXPECT_THROW(r.add(late, 1.5), std::invalid_argument);  // before the last horizon
  EXPECT_THROW(r.add({}, 0.5), std::invalid_argument);    // the horizon going back
  const std::vector<SoundEvent> unsorted{pluck(1.6, 1, 64), pluck(1.2, 2, 59)};
  EXPECT_THROW(r.add(unsorted, 2.0), std::invalid_argument);
  EXPECT_GT(r.finish(), 0u);
}

TEST(GuitarSynth, AStreamedRenderStopsAtTheSinksException) {
  std::vector<SoundEvent> events{pluck(0.0, 1, 64), pluck(2.0, 6, 40)};
  int calls = 0;
  EXPECT_THROW(synth::render_offline_stream(events, synth::SynthConfig{},
                                            [&](std::span<const float>) {
                                              if (++calls == 3) throw std::runtime_error("disk full");
                                            }),
               std::runtime_error);
  EXPECT_EQ(calls, 3);
}

TEST(GuitarSynth, NothingToRenderStreamsNothing) {
  int calls = 0;
  EXPECT_EQ(synth::render_offline_stream(
                {}, synth::SynthConfig{}, [&](std::span<const float>) { ++calls; }, 0.0),
            0u);
  EXPECT_EQ(calls, 0);
}

TEST(GuitarSynth, OptionNames) {
  EXPECT_EQ(synth::parse_string_set("steel"), synth::StringSet::kSteel);
  EXPECT_EQ(synth::parse_string_set("nylon"), synth::StringSet::kNylon);
  EXPECT_FALSE(synth::parse_string_set("gut"));
  EXPECT_EQ(synth::parse_attack("nail"), synth::Attack::kNail);
  EXPECT_FALSE(synth::parse_attack("pick"));
}
