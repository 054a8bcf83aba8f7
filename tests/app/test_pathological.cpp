// Pathological MIDI files through `tab` and `render`: each must do something sensible and say so
// with a warning: a tempo change every tick, a zero-length note, a note held for an hour, 128 notes
// at once, and one pitch six times at once.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "child_process.h"

namespace fs = std::filesystem;
using namespace gtr::test;

namespace {

bool contains(const std::string& s, const std::string& what) { return s.find(what) != std::string::npos; }

struct Outcome {
  ChildResult tab;       // tab --format json
  nlohmann::json notes;  // its notes
  ChildResult render;    // render -o x.wav
  std::uintmax_t wav_bytes = 0;
};

Outcome run_both(const std::string& name, const std::vector<SmfEvent>& events) {
  const fs::path dir = fresh_dir("patho_" + name);
  const fs::path mid = dir / (name + ".mid");
  write_bytes(mid, smf_bytes(events));
  Outcome o;
  o.tab = run_guitarist({"tab", "--format", "json", mid.string()});
  EXPECT_EQ(o.tab.exit_code, 0) << o.tab.err;
  if (o.tab.exit_code == 0) o.notes = nlohmann::json::parse(o.tab.out)["notes"];
  const fs::path wav = dir / "x.wav";
  o.render = run_guitarist({"render", mid.string(), "-o", wav.string()});
  EXPECT_EQ(o.render.exit_code, 0) << o.render.err;
  std::error_code ec;
  o.wav_bytes = fs::file_size(wav, ec);
  EXPECT_GT(o.wav_bytes, 44u);
  for (const char* bad : {"Sanitizer", "runtime error:", "terminate called"}) {
    EXPECT_FALSE(contains(o.tab.err, bad)) << o.tab.err;
    EXPECT_FALSE(contains(o.render.err, bad)) << o.render.err;
  }
  fs::remove_all(dir);
  return o;
}

// The 16-bit mono WAV's length at 48 kHz.
double wav_seconds(std::uintmax_t bytes) { return static_cast<double>(bytes - 44) / (48000.0 * 2); }

}  // namespace

TEST(Pathological, TempoChangeAtEveryTickIsAppliedExactlyAndReported) {
  // 8 quarter notes; every tick alternates 140 bpm (428571 us) and 100 bpm (600000 us).
  std::vector<SmfEvent> ev;
  for (std::uint32_t t = 0; t < 8 * 480; ++t) {
    ev.push_back(tempo(t, t % 2 ? 600000 : 428571));
    if (t % 480 == 0) ev.push_back(note_on(t, 60 + static_cast<int>(t / 480)));
    if (t % 480 == 400) ev.push_back(note_off(t, 60 + static_cast<int>(t / 480)));
  }
  const Outcome o = run_both("tempo_every_tick", ev);
  ASSERT_EQ(o.notes.size(), 8u);
  // A quarter lasts 240 ticks of each tempo: (428571 + 600000) / 2 us.
  for (std::size_t i = 0; i < 8; ++i)
    EXPECT_NEAR(o.notes[i]["onset_s"].get<double>(), static_cast<double>(i) * 0.5142855, 1e-5) << i;
  EXPECT_TRUE(contains(o.tab.err, "3840 tempo changes")) << o.tab.err;
  EXPECT_TRUE(contains(o.render.err, "tempo changes")) << o.render.err;
  EXPECT_NEAR(wav_seconds(o.wav_bytes), 7 * 0.5142855 + 400 / 480.0 * 0.5142855, 3.0);  // plus the ring-out
}

TEST(Pathological, ZeroLengthNoteIsPluckedBrieflyAndReported) {
  const std::vector<SmfEvent> ev = {note_on(0, 60),    note_off(400, 60), note_on(480, 64),
                                    note_off(480, 64), note_on(960, 67),  note_off(1400, 67)};
  const Outcome o = run_both("zero_length", ev);
  ASSERT_EQ(o.notes.size(), 3u);
  EXPECT_EQ(o.notes[1]["pitch"], 64);
  EXPECT_NEAR(o.notes[1]["duration_s"].get<double>(), 0.05, 1e-9);
  EXPECT_TRUE(contains(o.tab.err, "1 notes of zero length (first E4 at 0.500 s)")) << o.tab.err;
  EXPECT_TRUE(contains(o.render.err, "zero length")) << o.render.err;
  EXPECT_TRUE(contains(o.render.err, "3 notes: 3 hit")) << o.render.err;
}

TEST(Pathological, NoteHeldAnHourIsCutAndTheRenderEndsWithTheSound) {
  // A2 held 7200 beats at 120 bpm (one hour), with a short E4 on top.
  const std::vector<SmfEvent> ev = {note_on(0, 45), note_on(480, 64), note_off(900, 64), note_off(7200 * 480, 45)};
  const Outcome o = run_both("held_hour", ev);
  ASSERT_EQ(o.notes.size(), 2u);
  EXPECT_NEAR(o.notes[0]["duration_s"].get<double>(), 30.0, 1e-9);
  EXPECT_TRUE(contains(o.tab.err, "the longest 3600.0 s")) << o.tab.err;
  EXPECT_TRUE(contains(o.render.err, "cut to 30.0 s")) << o.render.err;
  // Not an hour of audio: the cut note and its ring-out.
  EXPECT_GT(wav_seconds(o.wav_bytes), 29.0);
  EXPECT_LT(wav_seconds(o.wav_bytes), 40.0);
}

TEST(Pathological, AllOf128NotesAtOnceBecomeSixOnSixStrings) {
  std::vector<SmfEvent> ev;
  for (int p = 0; p < 128; ++p) ev.push_back(note_on(0, p));
  for (int p = 0; p < 128; ++p) ev.push_back(note_off(960, p));
  const Outcome o = run_both("all_128", ev);
  ASSERT_EQ(o.notes.size(), 6u);
  std::set<int> strings, pitches;
  for (const auto& n : o.notes) strings.insert(n["string"].get<int>()), pitches.insert(n["pitch"].get<int>());
  EXPECT_EQ(strings.size(), 6u) << o.tab.out;
  EXPECT_EQ(pitches.size(), 6u);
  EXPECT_TRUE(contains(o.tab.err, "a guitar has six strings")) << o.tab.err;
  EXPECT_TRUE(contains(o.tab.err, "unison")) << o.tab.err;  // the octave-folded copies
  EXPECT_FALSE(contains(o.tab.err, "doubled a string")) << o.tab.err;
}

TEST(Pathological, OnePitchSixTimesAtOnceIsPlayedOnce) {
  std::vector<SmfEvent> ev;
  for (int c = 0; c < 6; ++c) ev.push_back(note_on(0, 64, 60 + c * 10, c));
  for (int c = 0; c < 6; ++c) ev.push_back(note_off(960, 64, c));
  const Outcome o = run_both("unison6", ev);
  ASSERT_EQ(o.notes.size(), 1u) << o.tab.out;
  EXPECT_EQ(o.notes[0]["pitch"], 64);
  EXPECT_EQ(o.notes[0]["velocity"], 110);  // the loudest copy
  EXPECT_TRUE(contains(o.tab.err, "5 notes doubled the same pitch at the same time (first E4 at 0.000 s)"))
      << o.tab.err;
  EXPECT_TRUE(contains(o.render.err, "1 notes: 1 hit")) << o.render.err;
}

// `render` streams its samples to the WAV: a piece 40 times longer (the same two notes, further
// apart) needs no more memory. Rendered in memory, the 40-minute one at 8 kHz would hold 77 MB of
// float samples (19.2 M frames) on top of the 1-minute one's.
TEST(Pathological, RenderMemoryDoesNotGrowWithTheLength) {
  const fs::path dir = fresh_dir("patho_long");
  auto peak_mb = [&](int minutes) {
    const fs::path mid = dir / ("m" + std::to_string(minutes) + ".mid");
    const auto end = static_cast<std::uint32_t>(minutes * 120 * 480);  // 120 bpm
    write_bytes(mid, smf_bytes({note_on(0, 45), note_off(480, 45), note_on(end, 64), note_off(end + 480, 64)}));
    const fs::path wav = dir / "x.wav";
    const ChildResult r =
        run_guitarist({"render", mid.string(), "-o", wav.string(), "--rate", "8000", "--performance", "ideal"});
    EXPECT_EQ(r.exit_code, 0) << r.err;
    std::error_code ec;
    EXPECT_NEAR(static_cast<double>(fs::file_size(wav, ec) - 44) / (2 * 8000.0), minutes * 60.0 + 2.0, 2.0);
    fs::remove(wav, ec);
    return static_cast<double>(r.peak_rss_kb) / 1024.0;
  };
  const double short_mb = peak_mb(1), long_mb = peak_mb(40);
  EXPECT_LT(long_mb - short_mb, 20.0) << "peak " << short_mb << " MB for 1 min, " << long_mb << " MB for 40 min";
  fs::remove_all(dir);
}
