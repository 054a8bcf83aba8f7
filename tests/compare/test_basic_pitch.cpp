// The learned transcriber: Basic Pitch's note creation on made-up posteriorgrams (no model), the
// model's loader on missing and damaged files, and, with the model the build fetched, blind
// transcription of our synth and the audio-against-audio comparison through it.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <numbers>
#include <string>

#include "gtr/compare/basic_pitch.h"
#include "gtr/compare/compare.h"
#include "gtr/core/error.h"
#include "gtr/midi/smf_reader.h"
#include "gtr/midi/smf_writer.h"
#include "render_helpers.h"
#include "shared_data.h"

using namespace gtr;
namespace fs = std::filesystem;

namespace {

// The folder the build fetched the model into (cmake/BasicPitch.cmake), or empty.
std::string model_dir() {
  const std::string dir = GTR_TEST_BASIC_PITCH_DIR;
  return !dir.empty() && fs::exists(fs::path(dir) / "model.json") ? dir : std::string{};
}

#define REQUIRE_MODEL()                                                                                 \
  if (model_dir().empty())                                                                              \
  GTEST_SKIP() << "the Basic Pitch model was not fetched (configure with -DGTR_FETCH_BASIC_PITCH=ON): " \
                  "expected it under <build>/models/basic-pitch"

const compare::BasicPitch& model() {
  static const compare::BasicPitch m(model_dir());
  return m;
}

// A fresh folder under the compare tests' scratch folder (removed after a clean run).
fs::path scratch(const std::string& name) {
  const fs::path p = test::scratch_dir() / ("basic_pitch_" + name);
  fs::remove_all(p);
  fs::create_directories(p);
  return p;
}

std::string message_of(const std::string& dir) {
  try {
    compare::BasicPitch m(dir);
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}

// A scale up and chords: 2 notes a second, then four three-note chords.
Score passage() {
  Score s;
  const int scale[] = {52, 54, 56, 57, 59, 61, 63, 64, 66, 68, 69, 71};
  double t = 0.2;
  for (int p : scale) {
    s.notes.push_back({t, 0.45, p, 90, 0, 0});
    t += 0.5;
  }
  const std::vector<std::vector<int>> chords{{45, 52, 57}, {47, 54, 59}, {40, 52, 59}, {45, 57, 64}};
  for (const auto& c : chords) {
    for (int p : c) s.notes.push_back({t, 0.9, p, 90, 0, 0});
    t += 1.0;
  }
  sort_notes(s);
  update_length(s);
  return s;
}

std::vector<compare::TimedPitch> timed(const Score& s) {
  std::vector<compare::TimedPitch> v;
  for (const Note& n : s.notes) v.push_back({n.onset_s, n.onset_s + n.duration_s, static_cast<double>(n.pitch)});
  return v;
}

}  // namespace

TEST(BasicPitchNotes, OnsetPeakAndSustainMakeOneNote) {
  compare::Posteriorgrams p;
  p.frames = 100;
  p.note.assign(p.frames * compare::kBasicPitchNotes, 0.0f);
  p.onset = p.note;
  p.contour.assign(p.frames * compare::kBasicPitchContourBins, 0.0f);
  const int bin = 40;  // MIDI 61
  for (int t = 10; t < 40; ++t) p.note[static_cast<std::size_t>(t) * compare::kBasicPitchNotes + bin] = 0.8f;
  p.onset[10 * compare::kBasicPitchNotes + bin] = 0.9f;
  // A second pitch held only 6 frames: shorter than the 11-frame minimum, so no note.
  for (int t = 60; t < 66; ++t) p.note[static_cast<std::size_t>(t) * compare::kBasicPitchNotes + 20] = 0.8f;
  p.onset[60 * compare::kBasicPitchNotes + 20] = 0.9f;
  compare::NoteCreationOptions o;
  o.melodia_trick = false;
  const auto notes = compare::notes_from_posteriorgrams(p, o);
  ASSERT_EQ(notes.size(), 1u);
  EXPECT_EQ(notes[0].pitch, 61);
  EXPECT_EQ(notes[0].start_frame, 10);
  EXPECT_EQ(notes[0].end_frame, 40);
  EXPECT_NEAR(notes[0].amplitude, 0.8f, 1e-6);
  // An onset under the threshold starts nothing; the melodia trick then finds the sustain alone.
  p.onset[10 * compare::kBasicPitchNotes + bin] = 0.4f;
  o.infer_onsets = false;
  EXPECT_TRUE(compare::notes_from_posteriorgrams(p, o).empty());
  o.melodia_trick = true;
  const auto melodia = compare::notes_from_posteriorgrams(p, o);
  ASSERT_EQ(melodia.size(), 1u);
  EXPECT_EQ(melodia[0].pitch, 61);
  EXPECT_EQ(melodia[0].start_frame, 10);
}

TEST(BasicPitchNotes, FrameTimesFollowBasicPitch) {
  // 256 / 22050 s a frame, less 10.3 ms for every 172-frame window before it.
  EXPECT_NEAR(compare::model_frame_time(0), 0.0, 1e-12);
  EXPECT_NEAR(compare::model_frame_time(100), 100 * 256 / 22050.0, 1e-12);
  EXPECT_NEAR(compare::model_frame_time(172), 172 * 256 / 22050.0 - 0.010327, 1e-5);
}

TEST(BasicPitchResample, KeepsASineAndItsPitch) {
  compare::MonoAudio a;
  a.sample_rate = 48000.0;
  for (int i = 0; i < 48000; ++i)
    a.samples.push_back(0.5f * static_cast<float>(std::sin(2 * std::numbers::pi * 440.0 * i / 48000.0)));
  const auto r = compare::resample(a, compare::kBasicPitchRate);
  ASSERT_EQ(r.size(), 22050u);
  double err = 0.0;
  for (std::size_t i = 1000; i < 21000; ++i)
    err =
        std::max(err, std::abs(r[i] - 0.5 * std::sin(2 * std::numbers::pi * 440.0 * static_cast<double>(i) / 22050.0)));
  EXPECT_LT(err, 2e-3);
  // 15 kHz is above the new Nyquist: it must be gone, not folded down to 7 kHz (away from the
  // ends, where the signal starts and stops abruptly).
  for (int i = 0; i < 48000; ++i)
    a.samples[static_cast<std::size_t>(i)] =
        0.5f * static_cast<float>(std::sin(2 * std::numbers::pi * 15000.0 * i / 48000.0));
  double peak = 0.0;
  const auto high = compare::resample(a, compare::kBasicPitchRate);
  for (std::size_t i = 1000; i < 21000; ++i) peak = std::max(peak, static_cast<double>(std::abs(high[i])));
  EXPECT_LT(peak, 1e-3);
}

TEST(BasicPitchModel, MissingModelSaysWhere) {
  const std::string msg = message_of("/nonexistent/basic-pitch");
  EXPECT_NE(msg.find("/nonexistent/basic-pitch/model.json"), std::string::npos) << msg;
  EXPECT_NE(msg.find("fetched at build time"), std::string::npos) << msg;
  EXPECT_NE(message_of("").find("GTR_BASIC_PITCH_MODEL"), std::string::npos);
}

TEST(BasicPitchModel, DamagedFilesAreNamed) {
  REQUIRE_MODEL();
  const fs::path src = model_dir();
  // A truncated weight shard: the error names the shard and the bytes it lacks.
  const fs::path cut = scratch("truncated");
  fs::copy_file(src / "model.json", cut / "model.json");
  {
    std::ifstream in(src / "group1-shard1of1.bin", std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    std::ofstream(cut / "group1-shard1of1.bin", std::ios::binary)
        .write(bytes.data(), static_cast<long>(bytes.size() / 2));
  }
  std::string msg = message_of(cut.string());
  EXPECT_NE(msg.find((cut / "group1-shard1of1.bin").string()), std::string::npos) << msg;
  EXPECT_NE(msg.find("truncated"), std::string::npos) << msg;
  // model.json cut short: not JSON, named.
  const fs::path bad = scratch("badjson");
  fs::copy_file(src / "group1-shard1of1.bin", bad / "group1-shard1of1.bin");
  {
    std::ifstream in(src / "model.json");
    std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    std::ofstream(bad / "model.json") << text.substr(0, text.size() / 3);
  }
  msg = message_of(bad.string());
  EXPECT_NE(msg.find((bad / "model.json").string()), std::string::npos) << msg;
  EXPECT_NE(msg.find("not valid JSON"), std::string::npos) << msg;
  // The shard missing.
  fs::remove(bad / "group1-shard1of1.bin");
  msg = message_of(src.string() + "/../basic-pitch-nowhere");
  EXPECT_NE(msg.find("model.json"), std::string::npos) << msg;
  fs::remove_all(cut);
  fs::remove_all(bad);
}

TEST(BasicPitchModel, BlindTranscriptionOfOurSynth) {
  REQUIRE_MODEL();
  const Score s = passage();
  const auto audio = test::render_with_our_synth(s);
  const auto notes = compare::transcribe_basic_pitch(audio, model());
  std::vector<compare::TimedPitch> est;
  for (const auto& n : notes) est.push_back({n.onset_s, n.offset_s, static_cast<double>(n.pitch)});
  const auto ref = timed(s);
  const auto scores = compare::make_scores(compare::match_notes(ref, est).size(), ref.size(), est.size());
  // Measured 0.92 (24 notes; nylon strings, body on). Blind, so a few octave errors are expected.
  EXPECT_GE(scores.f1, 0.85) << "precision " << scores.precision << " recall " << scores.recall;
}

TEST(BasicPitchModel, AudioAgainstAudioCatchesWrongNotes) {
  REQUIRE_MODEL();
  const Score s = passage();
  const auto audio = test::render_with_our_synth(s);
  const auto reference = test::render_with_our_synth(s);
  const auto played = timed(s);
  const auto same = compare::compare_to_audio_learned(audio, reference, model(), &played);
  // Measured: 1.000 the same; 20 of 24 matched with four notes changed.
  EXPECT_GE(same.scores.f1, 0.95) << "precision " << same.scores.precision << " recall " << same.scores.recall;
  // The reference plays four scale notes a semitone higher: those are wrong notes in the audio.
  Score changed = s;
  int moved = 0;
  for (Note& n : changed.notes)
    if (n.onset_s < 6.0 && n.pitch % 3 == 0 && moved < 4) ++n.pitch, ++moved;
  ASSERT_EQ(moved, 4);
  const auto other = test::render_with_our_synth(changed);
  const auto wrong = compare::compare_to_audio_learned(audio, other, model(), &played);
  EXPECT_LE(wrong.scores.matched + 4, same.scores.matched) << "matched " << wrong.scores.matched;
  int wrong_errors = 0;
  for (const auto& e : wrong.errors) wrong_errors += e.kind == compare::ErrorKind::kWrong;
  EXPECT_GE(wrong_errors, 3);
}

TEST(BasicPitchCommand, CompareAgainstARecordingAndAMissingModel) {
  REQUIRE_MODEL();
  const auto dir = scratch("cli");
  const auto mid = dir / "passage.mid", wav = dir / "ours.wav", ref = dir / "ref.wav", out = dir / "out.json",
             html = dir / "out.html", err = dir / "err.txt";
  const auto bytes = midi::write_smf(passage());
  std::ofstream(mid, std::ios::binary)
      .write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
  const std::string bin = test::guitarist_binary().string();
  ASSERT_EQ(
      std::system(
          (bin + " render '" + mid.string() + "' --performance ideal -o '" + wav.string() + "' 2>/dev/null").c_str()),
      0);
  ASSERT_EQ(std::system((bin + " render '" + mid.string() + "' --performance ideal --strings steel -o '" +
                         ref.string() + "' 2>/dev/null")
                            .c_str()),
            0);
  // Our render (with what it plays) against the steel-string one, through Basic Pitch.
  ASSERT_EQ(std::system((bin + " compare '" + wav.string() + "' '" + ref.string() + "' --audio-notes '" + mid.string() +
                         "' --json --report '" + html.string() + "' > '" + out.string() + "' 2>/dev/null")
                            .c_str()),
            0);
  std::ifstream jf(out);
  const auto j = nlohmann::json::parse(jf);
  EXPECT_GE(j["f1"].get<double>(), 0.9) << j.dump();
  EXPECT_EQ(j["transcriber"], "basic-pitch");
  std::ifstream hf(html);
  const std::string page((std::istreambuf_iterator<char>(hf)), std::istreambuf_iterator<char>());
  EXPECT_NE(page.find("transcribed by Basic Pitch"), std::string::npos);
  EXPECT_NE(page.find("<svg"), std::string::npos);
  // `transcribe`: the notes as JSON and as MIDI, the scale's first note among them.
  const auto notes_json = dir / "notes.json", notes_mid = dir / "notes.mid";
  ASSERT_EQ(std::system((bin + " transcribe '" + wav.string() + "' --json > '" + notes_json.string() + "'").c_str()),
            0);
  std::ifstream nf(notes_json);
  const auto notes = nlohmann::json::parse(nf);
  EXPECT_GE(notes.size(), 20u);
  bool first = false;
  for (const auto& n : notes) first = first || (n["pitch"] == 52 && std::abs(n["onset_s"].get<double>() - 0.2) < 0.05);
  EXPECT_TRUE(first) << notes.dump();
  ASSERT_EQ(
      std::system((bin + " transcribe '" + wav.string() + "' -o '" + notes_mid.string() + "' 2>/dev/null").c_str()), 0);
  EXPECT_EQ(midi::read_smf_file(notes_mid.string()).notes.size(), notes.size());
  // Without the model: exit 1, and the message says which file is missing.
  EXPECT_NE(std::system(("GTR_BASIC_PITCH_MODEL=/nonexistent " + bin + " compare '" + wav.string() + "' '" +
                         ref.string() + "' 2> '" + err.string() + "'")
                            .c_str()),
            0);
  std::ifstream ef(err);
  const std::string text((std::istreambuf_iterator<char>(ef)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("/nonexistent/model.json"), std::string::npos) << text;
  fs::remove_all(dir);
}
