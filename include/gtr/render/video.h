// Offscreen video: every frame t = i / fps drawn through OffscreenRenderer and either piped as raw
// RGB to an `ffmpeg` child process (H.264, yuv420p, with the synth's WAV muxed as AAC) or written as
// PNG files. The frame count is ceil(duration * fps), so the picture ends within one frame of the
// sound and frame i shows exactly the time i / fps the audio is at.
//
// The video goes to a temporary name beside the output (registered for the app's signal handler)
// and is renamed into place only when ffmpeg succeeds. A progress bar with an ETA goes to stderr.
// Headless: run under `xvfb-run -a -s "-screen 0 1920x1080x24"` (Mesa llvmpipe).
// Threads: main thread (GLFW).
#pragma once

#include <functional>
#include <string>

#include "gtr/ik/scene.h"
#include "gtr/render/camera.h"
#include "gtr/render/frame_input.h"

namespace gtr::render {

struct VideoOptions {
  std::string output_path;  // .mp4, .mkv or .mov (by extension); empty = no video file
  std::string frames_dir;   // PNG frames frame_000000.png ... (created if missing); empty = none
  std::string audio_wav;    // muxed as AAC; empty = a silent video
  int width = 1280, height = 720;
  double fps = 60.0;
  double duration_s = 0.0;  // > 0: the length of the music
  CameraPreset camera = CameraPreset::kAudience;
  std::string ffmpeg = "ffmpeg";
  int crf = 20;  // x264 quality
  std::string x264_preset = "veryfast";
  int msaa_samples = 4;
  bool progress = true;  // the bar on stderr
};

struct VideoStats {
  long frames = 0;
  double wall_s = 0.0;    // the whole job
  double render_s = 0.0;  // drawing and reading back frames (GL)
  double output_s = 0.0;  // writing to ffmpeg (includes waiting for the encoder) or PNG files
};

// Builds the FrameInput for time t (seconds). Called once per frame, in order.
using FrameSource = std::function<void(double t_s, FrameInput& out)>;

// Throws gtr::InputError naming the output (cannot write, ffmpeg missing or failing: with the end
// of ffmpeg's log) or std::runtime_error when no GL context can be made.
VideoStats render_video(const ik::Scene& scene, const VideoOptions& options, const FrameSource& source);

// True when `path` ends in an extension render_video writes as video (.mp4 .mkv .mov).
bool is_video_path(const std::string& path);

}  // namespace gtr::render
