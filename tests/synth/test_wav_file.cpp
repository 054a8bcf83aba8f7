// synth::WavWriter (the streamed WAV of `guitarist render`) against write_wav: the same bytes
// however the samples arrive, nothing under the final name until commit(), nothing left behind
// when it is abandoned.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <span>
#include <string>
#include <vector>

#include "gtr/core/error.h"
#include "gtr/synth/guitar_synth.h"
#include "gtr/synth/wav_file.h"
#include "gtr/synth/wav_recorder.h"

namespace fs = std::filesystem;
using namespace gtr;

namespace {

fs::path fresh_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("gtr_wav_" + std::to_string(::getpid()) + "_" + name);
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

std::string bytes_of(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>()};
}

std::vector<std::string> entries(const fs::path& dir) {
  std::vector<std::string> out;
  for (const auto& e : fs::directory_iterator(dir)) out.push_back(e.path().filename().string());
  return out;
}

// A sweep past full scale both ways, so the clipping of the 16-bit conversion is exercised too.
std::vector<float> samples(std::size_t n) {
  std::vector<float> x(n);
  for (std::size_t i = 0; i < n; ++i) x[i] = 1.3f * std::sin(0.001f * static_cast<float>(i * i % 100003));
  return x;
}

}  // namespace

TEST(WavWriter, UnevenPiecesGiveTheBytesOfOneWrite) {
  const fs::path dir = fresh_dir("same");
  const auto x = samples(100000);
  synth::write_wav((dir / "whole.wav").string(), x, 44100.0);
  {
    synth::WavWriter w((dir / "pieces.wav").string(), 44100.0);
    std::size_t pos = 0, step = 1;
    while (pos < x.size()) {
      const std::size_t n = std::min(step, x.size() - pos);
      w.write(std::span<const float>(x.data() + pos, n));
      pos += n;
      step = step * 3 + 1;  // 1, 4, 13, ... 29524, then the rest
    }
    EXPECT_EQ(w.frames_written(), x.size());
    EXPECT_FALSE(fs::exists(dir / "pieces.wav")) << "under the final name before commit()";
    w.commit();
  }
  const std::string whole = bytes_of(dir / "whole.wav");
  EXPECT_EQ(whole.size(), 44u + 2u * x.size());
  EXPECT_EQ(bytes_of(dir / "pieces.wav"), whole);
  const auto back = synth::read_audio((dir / "pieces.wav").string());
  ASSERT_EQ(back.samples.size(), x.size());
  EXPECT_EQ(back.sample_rate, 44100.0);
  for (std::size_t i = 0; i < x.size(); i += 997)
    EXPECT_NEAR(back.samples[i], std::clamp(x[i], -1.0f, 1.0f), 1.0 / 16384) << i;
  fs::remove_all(dir);
}

TEST(WavWriter, AbandonedLeavesNothing) {
  const fs::path dir = fresh_dir("abandon");
  {
    synth::WavWriter w((dir / "x.wav").string(), 48000.0);
    w.write(samples(5000));
    EXPECT_EQ(entries(dir).size(), 1u);  // the temporary
  }
  EXPECT_TRUE(entries(dir).empty());
  fs::remove_all(dir);
}

TEST(WavWriter, AMissingFolderIsNamed) {
  const fs::path dir = fresh_dir("missing");
  const std::string path = (dir / "gone" / "x.wav").string();
  try {
    synth::WavWriter w(path, 48000.0);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
  }
  EXPECT_TRUE(entries(dir).empty());
  fs::remove_all(dir);
}

TEST(WavWriter, WriteAfterCommitIsRefused) {
  const fs::path dir = fresh_dir("after");
  synth::WavWriter w((dir / "x.wav").string(), 48000.0);
  w.write(samples(10));
  w.commit();
  EXPECT_THROW(w.write(samples(10)), InputError);
  EXPECT_EQ(entries(dir), std::vector<std::string>{"x.wav"});
  fs::remove_all(dir);
}

// The live recording: what the same synth renders for the same events, written as it goes, whole
// under the final name only after finish(), and nothing left behind without it.
TEST(WavRecorder, RecordsWhatTheSynthRendersAndLeavesNothingUnfinished) {
  const fs::path dir = fresh_dir("recorder");
  synth::SynthConfig config;
  const SoundEvent pluck{0.01, 1, 64, 0.8f, SoundKind::kPluck};
  {
    synth::WavRecorder abandoned((dir / "gone.wav").string(), config);
    abandoned.add(pluck);
    abandoned.advance_to(4800);
    EXPECT_EQ(entries(dir).size(), 1u);  // the temporary
  }
  EXPECT_TRUE(entries(dir).empty());
  const std::string path = (dir / "take.wav").string();
  synth::WavRecorder r(path, config);
  r.add(pluck);
  r.advance_to(1000);
  r.advance_to(9600);  // in pieces, as the performer does
  EXPECT_EQ(r.frames(), 9600u);
  EXPECT_FALSE(fs::exists(path));
  r.finish();
  const auto back = synth::read_audio(path);
  ASSERT_EQ(back.samples.size(), 9600u);
  synth::GuitarSynth reference(config);
  std::vector<float> want(9600);
  std::vector<SoundEvent> events{pluck};
  reference.render(want.data(), want.size(), events);
  double peak = 0.0;
  for (std::size_t i = 0; i < want.size(); ++i) {
    EXPECT_NEAR(back.samples[i], want[i], 1.0 / (1 << 22)) << i;  // 24-bit
    peak = std::max(peak, static_cast<double>(std::abs(want[i])));
  }
  EXPECT_GT(peak, 0.05);
  fs::remove_all(dir);
}
