// The video job end to end: frames from the posed performance, the synth's audio, ffmpeg, ffprobe.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "gtr/core/error.h"
#include "gtr/perform/ideal_performance.h"
#include "gtr/render/performance_frames.h"
#include "gtr/synth/guitar_synth.h"
#include "gtr/synth/wav_file.h"
#include "render_fixture.h"

namespace gtr::render {
namespace {

using test::out_dir;
using test::Piece;

std::string run(const std::string& cmd) {
  std::string out;
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return out;
  char buf[4096];
  std::size_t n;
  while ((n = fread(buf, 1, sizeof buf, p)) > 0) out.append(buf, n);
  pclose(p);
  return out;
}

bool have(const char* tool) {
  return std::system((std::string("command -v ") + tool + " >/dev/null 2>&1").c_str()) == 0;
}

Piece three_notes() {
  Piece p;
  p.add(2, 5, 1, 0.25, 0.4);
  p.add(3, 7, 3, 0.75, 0.4);
  p.add(5, 3, 2, 1.1, 0.5, fingering::PluckFinger::kThumb);
  return p;
}

TEST(Video, Mp4HasH264AndAacOfTheMusicsLength) {
  GTR_REQUIRE_DISPLAY();
  if (!have("ffmpeg") || !have("ffprobe")) GTEST_SKIP() << "ffmpeg/ffprobe not installed (Debian package ffmpeg)";
  Piece p = three_notes();
  const auto events = perform::ideal_performance(p.score, p.plan, p.board);
  synth::SynthConfig sc;
  const auto samples = synth::render_offline(events, sc, 0.5);
  const double duration = static_cast<double>(samples.size()) / sc.sample_rate;
  const std::string wav = (out_dir() / "video_audio.wav").string();
  synth::write_wav(wav, samples, sc.sample_rate);

  PerformanceFrames frames(p.score, p.plan, p.board, nullptr, events, {"Three notes", "intermediate", 3, "window"});
  VideoOptions o;
  o.output_path = (out_dir() / "three_notes.mp4").string();
  std::filesystem::remove(o.output_path);
  o.audio_wav = wav;
  o.width = 320;
  o.height = 180;
  o.fps = 30;
  o.duration_s = duration;
  o.progress = false;
  const VideoStats st = render_performance_video(frames, o);
  const long expected_frames = static_cast<long>(std::ceil(duration * o.fps - 1e-6));
  EXPECT_EQ(st.frames, expected_frames);

  const auto info = nlohmann::json::parse(
      run("ffprobe -v error -count_frames -show_streams -show_format -of json '" + o.output_path + "'"));
  ASSERT_EQ(info["streams"].size(), 2u);
  bool saw_video = false, saw_audio = false;
  for (const auto& s : info["streams"]) {
    if (s["codec_type"] == "video") {
      saw_video = true;
      EXPECT_EQ(s["codec_name"], "h264");
      EXPECT_EQ(s["width"], 320);
      EXPECT_EQ(s["height"], 180);
      EXPECT_EQ(s["r_frame_rate"], "30/1");
      EXPECT_EQ(s["pix_fmt"], "yuv420p");
      EXPECT_EQ(std::stol(s["nb_read_frames"].get<std::string>()), expected_frames);
      EXPECT_NEAR(std::stod(s["duration"].get<std::string>()), duration, 1.0 / o.fps + 1e-6);
    } else if (s["codec_type"] == "audio") {
      saw_audio = true;
      EXPECT_EQ(s["codec_name"], "aac");
      EXPECT_EQ(s["sample_rate"], "48000");
      // AAC frames are 1024 samples: the stream may be up to one AAC frame longer.
      EXPECT_NEAR(std::stod(s["duration"].get<std::string>()), duration, 1024.0 / 48000.0 + 1e-3);
    }
  }
  EXPECT_TRUE(saw_video);
  EXPECT_TRUE(saw_audio);
  EXPECT_NEAR(std::stod(info["format"]["duration"].get<std::string>()), duration, 1.0 / o.fps + 0.03);
  // Nothing left behind but the video itself.
  for (const auto& e : std::filesystem::directory_iterator(out_dir()))
    EXPECT_EQ(e.path().filename().string().find(".three_notes.mp4.tmp"), std::string::npos) << e.path();
}

TEST(Video, FramesFolderGetsOnePngPerFrame) {
  GTR_REQUIRE_DISPLAY();
  Piece p = three_notes();
  const auto events = perform::ideal_performance(p.score, p.plan, p.board);
  PerformanceFrames frames(p.score, p.plan, p.board, nullptr, events, {});
  VideoOptions o;
  o.frames_dir = (out_dir() / "frames").string();
  std::filesystem::remove_all(o.frames_dir);
  o.width = 160;
  o.height = 90;
  o.fps = 20;
  o.duration_s = 0.5;
  o.progress = false;
  EXPECT_EQ(render_performance_video(frames, o).frames, 10);
  int n = 0;
  for (const auto& e : std::filesystem::directory_iterator(o.frames_dir)) {
    ++n;
    std::ifstream f(e.path(), std::ios::binary);
    char sig[8];
    f.read(sig, 8);
    EXPECT_EQ(std::string(sig, 8), std::string("\x89PNG\r\n\x1a\n", 8));
  }
  EXPECT_EQ(n, 10);
  EXPECT_TRUE(std::filesystem::exists(std::filesystem::path(o.frames_dir) / "frame_000009.png"));
}

TEST(Video, MissingEncoderIsAnInputErrorAndLeavesNoFile) {
  GTR_REQUIRE_DISPLAY();
  Piece p = three_notes();
  PerformanceFrames frames(p.score, p.plan, p.board, nullptr, {}, {});
  VideoOptions o;
  o.output_path = (out_dir() / "never.mp4").string();
  o.ffmpeg = "/nonexistent/ffmpeg";
  o.width = 160;
  o.height = 90;
  o.duration_s = 0.2;
  o.progress = false;
  EXPECT_THROW(render_performance_video(frames, o), InputError);
  EXPECT_FALSE(std::filesystem::exists(o.output_path));
  o.width = 161;  // odd: H.264 4:2:0 cannot take it
  o.ffmpeg = "ffmpeg";
  EXPECT_THROW(render_performance_video(frames, o), InputError);
}

}  // namespace
}  // namespace gtr::render
