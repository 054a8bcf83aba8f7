// The SMF writer, checked by reading its output back, plus the reader's robustness on cut and
// damaged copies of a valid file.
#include <gtest/gtest.h>

#include <cstdint>
#include <random>

#include "gtr/core/error.h"
#include "gtr/midi/smf_reader.h"
#include "gtr/midi/smf_writer.h"

namespace gtr::midi {
namespace {

Note note(double onset_s, double duration_s, int pitch, int channel = 0, int track = 0, int velocity = 80) {
  Note n;
  n.onset_s = onset_s;
  n.duration_s = duration_s;
  n.pitch = pitch;
  n.channel = channel;
  n.track = track;
  n.velocity = velocity;
  return n;
}

Score sample() {
  Score s;
  s.title = "Sample";
  s.tempo = {{0.0, 90.0}};
  s.notes = {note(0.0, 0.5, 64),           note(0.0, 1.0, 40, 0, 1, 100),
             note(0.25, 0.5, 64),  // overlap of one pitch
             note(1.0, 0.25, 59, 2, 2, 1), note(1.5, 0.0, 55),
             note(2.0, 1.0, 36, 9, 1)};
  s.length_s = 4.0;
  sort_notes(s);
  return s;
}

TEST(SmfWriter, RoundTrip) {
  const Score in = sample();
  ReadOptions o;
  o.include_drums = true;
  const Score out = read_smf(write_smf(in, 480), "round.mid", o);
  EXPECT_EQ(out.title, "Sample");
  ASSERT_EQ(out.tempo.size(), 1u);
  EXPECT_NEAR(out.tempo[0].bpm, 90.0, 1e-3);
  EXPECT_NEAR(out.length_s, 4.0, 1e-3);
  ASSERT_EQ(out.notes.size(), in.notes.size());
  const double tick_s = 60.0 / 90.0 / 480.0;
  for (std::size_t i = 0; i < in.notes.size(); ++i) {
    SCOPED_TRACE(i);
    EXPECT_NEAR(out.notes[i].onset_s, in.notes[i].onset_s, tick_s);
    // Zero-length notes keep one tick.
    EXPECT_NEAR(out.notes[i].duration_s, std::max(in.notes[i].duration_s, tick_s), tick_s);
    EXPECT_EQ(out.notes[i].pitch, in.notes[i].pitch);
    EXPECT_EQ(out.notes[i].channel, in.notes[i].channel);
    EXPECT_EQ(out.notes[i].track, in.notes[i].track);
    EXPECT_EQ(out.notes[i].velocity, in.notes[i].velocity);
  }
  EXPECT_TRUE(out.warnings.empty()) << out.warnings.front();
}

TEST(SmfWriter, Format0ForOneTrackFormat1ForSeveral) {
  Score one;
  one.notes = {note(0, 1, 60)};
  const auto a = write_smf(one);
  EXPECT_EQ(a.at(9), 0);   // format 0
  EXPECT_EQ(a.at(11), 1);  // one track
  EXPECT_EQ(a.at(12), 480 >> 8);
  EXPECT_EQ(a.at(13), 480 & 0xFF);
  const auto b = write_smf(sample(), 96);
  EXPECT_EQ(b.at(9), 1);
  EXPECT_EQ(b.at(11), 3);
}

TEST(SmfWriter, EmptyScoreIsAValidFile) {
  const Score s = read_smf(write_smf(Score{}), "empty.mid");
  EXPECT_TRUE(s.notes.empty());
  EXPECT_NEAR(s.tempo.at(0).bpm, 120.0, 1e-9);
}

TEST(SmfWriter, BadTicksPerQuarterThrows) {
  EXPECT_THROW(write_smf(Score{}, 0), std::invalid_argument);
  EXPECT_THROW(write_smf(Score{}, 0x8000), std::invalid_argument);
}

// A valid file with a bit of everything: meta, sysex, running status, two tracks.
std::vector<std::uint8_t> rich_file() {
  std::vector<std::uint8_t> f = write_smf(sample(), 96);
  // Add a third kind of event in front of track 0's events: a sysex (F0 03 7E 7F F7).
  // Find the first MTrk and splice in, fixing its length.
  for (std::size_t i = 14; i + 8 <= f.size(); ++i) {
    if (f[i] == 'M' && f[i + 1] == 'T' && f[i + 2] == 'r' && f[i + 3] == 'k') {
      const std::uint32_t len =
          (std::uint32_t{f[i + 4]} << 24) | (std::uint32_t{f[i + 5]} << 16) | (std::uint32_t{f[i + 6]} << 8) | f[i + 7];
      const std::vector<std::uint8_t> sysex{0x00, 0xF0, 0x03, 0x7E, 0x7F, 0xF7};
      f.insert(f.begin() + static_cast<std::ptrdiff_t>(i + 8), sysex.begin(), sysex.end());
      const std::uint32_t n = len + static_cast<std::uint32_t>(sysex.size());
      for (int k = 0; k < 4; ++k) f[i + 4 + static_cast<std::size_t>(k)] = static_cast<std::uint8_t>(n >> (24 - 8 * k));
      break;
    }
  }
  return f;
}

TEST(SmfReaderRobustness, TruncatedAtEveryLengthNeverCrashes) {
  const auto full = rich_file();
  ReadOptions with_drums;
  with_drums.include_drums = true;
  ASSERT_EQ(read_smf(full, "rich.mid", with_drums).notes.size(), 6u);
  for (std::size_t n = 0; n <= full.size(); ++n) {
    // A copy of exactly n bytes, so that any read past its end is a real overrun under ASan.
    const std::vector<std::uint8_t> cut(full.begin(), full.begin() + static_cast<std::ptrdiff_t>(n));
    try {
      const Score s = read_smf(cut, "cut.mid");
      EXPECT_GE(n, 22u) << "a file cut inside its header or first chunk header was accepted";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("cut.mid"), std::string::npos);
    }
  }
}

TEST(SmfReaderRobustness, RandomlyDamagedFilesNeverCrash) {
  const auto full = rich_file();
  std::mt19937 rng(12345);  // fixed seed: the same damage every run
  for (int round = 0; round < 3000; ++round) {
    auto f = full;
    const int flips = 1 + static_cast<int>(rng() % 4);
    for (int k = 0; k < flips; ++k) f[rng() % f.size()] = static_cast<std::uint8_t>(rng());
    try {
      const Score s = read_smf(f, "damaged.mid");
      for (const Note& n : s.notes) EXPECT_GE(n.duration_s, 0.0);
    } catch (const InputError&) {
    }
  }
}

}  // namespace
}  // namespace gtr::midi
