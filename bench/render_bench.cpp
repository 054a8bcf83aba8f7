// Renderer figures on this machine (llvmpipe under Xvfb on CI):
//   render_bench --benchmark_filter=Frame720p      frames per second drawing + reading back 720p
//   render_bench --benchmark_filter=VideoRealTime  real-time factor of the whole video job of the
//                                                  built-in piece (synth, WAV, frames, ffmpeg H.264)
// Run: xvfb-run -a -s "-screen 0 1920x1080x24" build/bench/render_bench
#include <benchmark/benchmark.h>
#include <sys/resource.h>

#include <chrono>
#include <filesystem>
#include <memory>

#include "gtr/core/builtin_piece.h"
#include "gtr/fingering/handrix.h"
#include "gtr/perform/ideal_performance.h"
#include "gtr/render/offscreen.h"
#include "gtr/render/performance_frames.h"
#include "gtr/synth/guitar_synth.h"
#include "gtr/synth/wav_file.h"

namespace {

// CPU seconds of this process (all threads: llvmpipe rasterises on worker threads) and, with
// children, of the finished ffmpeg. Machines shared with other jobs inflate wall times; CPU time
// per frame is the figure that carries over.
double cpu_s(int who) {
  rusage u{};
  getrusage(who, &u);
  return static_cast<double>(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
         1e-6 * static_cast<double>(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

struct Piece {
  gtr::Fretboard board;
  gtr::Score score = gtr::builtin_romance();
  gtr::fingering::Plan plan = gtr::fingering::plan_window(score, board);
  std::vector<gtr::SoundEvent> events = gtr::perform::ideal_performance(score, plan, board);
};

Piece& piece() {
  static Piece p;
  return p;
}

// Pose + FrameInput of one frame (CPU only: IK of both arms, adapter).
void BM_FrameInput(benchmark::State& state) {
  Piece& p = piece();
  gtr::render::PerformanceFrames frames(p.score, p.plan, p.board, nullptr, p.events,
                                        {"Romance", "intermediate", 6, "window"});
  gtr::render::FrameInput in;
  double t = 0.0;
  for (auto _ : state) {
    in = {};
    frames.frame(t, in);
    benchmark::DoNotOptimize(in.capsules.data());
    t += 1.0 / 60.0;
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_FrameInput)->Unit(benchmark::kMicrosecond);

// Drawing and reading back one 1280x720 frame (4x MSAA) of the posed performance.
void BM_Frame720p(benchmark::State& state) {
  if (!gtr::render::display_available()) {
    state.SkipWithError("no display: run under xvfb-run");
    return;
  }
  Piece& p = piece();
  gtr::render::PerformanceFrames frames(p.score, p.plan, p.board, nullptr, p.events,
                                        {"Romance", "intermediate", 6, "window"});
  gtr::render::OffscreenRenderer gl(frames.scene(), 1280, 720, static_cast<int>(state.range(0)));
  gtr::render::FrameInput in;
  frames.frame(10.0, in);
  const gtr::render::Camera cam =
      gtr::render::camera_preset(gtr::render::CameraPreset::kAudience, frames.scene(), in.fretting_hand_world_mm);
  gtr::render::RgbImage img;
  const double c0 = cpu_s(RUSAGE_SELF);
  for (auto _ : state) {
    gl.render(in, cam, img);
    benchmark::DoNotOptimize(img.rgb.data());
  }
  state.counters["fps"] = benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["cpu_ms_per_frame"] = 1e3 * (cpu_s(RUSAGE_SELF) - c0) / static_cast<double>(state.iterations());
  state.SetLabel(gl.gl_renderer());
}
BENCHMARK(BM_Frame720p)->Arg(4)->Arg(0)->Unit(benchmark::kMillisecond)->UseRealTime();

// The whole `render -o out.mp4` job of the built-in piece at 1280x720, 60 fps: audio, WAV, every
// frame, ffmpeg. realtime_factor = music seconds / wall seconds (> 1: faster than real time).
void BM_VideoRealTime(benchmark::State& state) {
  if (!gtr::render::display_available()) {
    state.SkipWithError("no display: run under xvfb-run");
    return;
  }
  Piece& p = piece();
  const auto dir = std::filesystem::temp_directory_path();
  const std::string wav = (dir / "render_bench.wav").string(), mp4 = (dir / "render_bench.mp4").string();
  double music_s = 0.0, wall_s = 0.0, frames_n = 0.0;
  const double c0 = cpu_s(RUSAGE_SELF) + cpu_s(RUSAGE_CHILDREN);
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    gtr::synth::SynthConfig sc;
    const auto samples = gtr::synth::render_offline(p.events, sc);
    gtr::synth::write_wav(wav, samples, sc.sample_rate);
    gtr::render::PerformanceFrames frames(p.score, p.plan, p.board, nullptr, p.events,
                                          {"Romance", "intermediate", 6, "window"});
    gtr::render::VideoOptions o;
    o.output_path = mp4;
    o.audio_wav = wav;
    o.duration_s = static_cast<double>(samples.size()) / sc.sample_rate;
    o.progress = false;
    const auto st = gtr::render::render_performance_video(frames, o);
    wall_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    music_s += o.duration_s;
    frames_n += static_cast<double>(st.frames);
  }
  state.counters["music_s"] = music_s / static_cast<double>(state.iterations());
  state.counters["realtime_factor"] = music_s / wall_s;
  state.counters["video_fps"] = frames_n / wall_s;
  // CPU seconds (ours + ffmpeg's) per second of music; / 2 cores gives the idle-machine factor.
  state.counters["cpu_s_per_music_s"] = (cpu_s(RUSAGE_SELF) + cpu_s(RUSAGE_CHILDREN) - c0) / music_s;
  std::filesystem::remove(wav);
  std::filesystem::remove(mp4);
}
BENCHMARK(BM_VideoRealTime)->Iterations(1)->Unit(benchmark::kSecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
