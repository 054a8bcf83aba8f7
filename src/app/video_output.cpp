// The video path of `render -o out.mp4` and `batch --video`: the animated guitarist through ffmpeg.
#include <cstdio>
#include <iostream>
#include <limits>
#include <memory>

#include "gtr/core/atomic_file.h"
#include "gtr/core/error.h"
#include "gtr/render/performance_frames.h"
#include "gtr/render/video.h"
#include "pipeline.h"

namespace gtr::app {

namespace {

// The hands of a video in hands mode, performed again as the frames reach them (the stream is
// deterministic: the same windows the samples were rendered from), the windows behind the frames
// dropped.
class StreamedHands {
 public:
  // `p`: the pipeline `run` made (its score and board; the first plan is made again, quietly).
  StreamedHands(const PipelineOptions& run, const Pipeline& p)
      : stream_(make_stream(p.score, p.board, run, make_plan(p.score, p.board, run.fingering))) {
    while (hands_.empty() && pull()) {
    }
    // The renderer keeps the first motion's scene (every window shares the body and the guitar).
    if (!hands_.empty()) first_ = hands_.segments().front().motion;
  }
  const ik::MotionSequence* hands() const { return hands_.empty() ? nullptr : &hands_; }
  // Before the frame at t: the windows performed past t, those before t's dropped.
  void reach(double t) {
    while (computed_to_s_ <= t && pull()) {
    }
    hands_.drop_before(t);
  }

 private:
  bool pull() {
    if (!stream_->next(chunk_)) return false;
    if (chunk_.motion) hands_.add(chunk_.from_s, chunk_.motion);
    computed_to_s_ = chunk_.to_s;
    return true;
  }
  std::unique_ptr<perform::PerformanceStream> stream_;
  perform::StreamChunk chunk_;
  ik::MotionSequence hands_;
  std::shared_ptr<const ik::Motion> first_;
  double computed_to_s_ = -std::numeric_limits<double>::infinity();
};

}  // namespace

// The picture of the same performance the samples are rendered from; for a video file the audio
// reaches ffmpeg through a temporary WAV beside the output, streamed like a WAV output.
void write_video(const VideoOutput& o, const PipelineOptions& run, const Pipeline& p,
                 const synth::SynthConfig& config) {
  const std::string& source = run.input.file;
  const FingeringOptions& fingering = run.fingering;
  render::VideoOptions v;
  if (std::sscanf(o.resolution.c_str(), "%dx%d", &v.width, &v.height) != 2)
    throw InputError("--resolution: expected WxH such as 1280x720, got '" + o.resolution + "'");
  const auto cam = render::parse_camera_preset(o.camera);
  if (!cam) throw InputError("--camera: expected audience, player, closeup or side, got '" + o.camera + "'");
  v.camera = *cam;
  v.fps = o.fps;
  v.frames_dir = o.frames_dir;
  v.duration_s = static_cast<double>(synth::offline_frames(p.performance.events, config)) / o.rate;
  std::string wav;
  if (is_video(o.output)) {
    v.output_path = o.output;
    wav = temporary_name_for(o.output) + ".wav";
    register_temporary(wav);
    try {
      stream_wav(wav, p, config, o.rate);
    } catch (const std::exception& e) {  // a full disk: the user knows the video's name, not ours
      std::remove(wav.c_str()), unregister_temporary(wav);
      throw InputError(o.output + ": not written: its audio track could not be written (" + e.what() + ")");
    }
    v.audio_wav = wav;
  }
  std::vector<int> outcomes;
  for (const auto& n : p.performance.notes) outcomes.push_back(n.status == perform::NoteStatus::kHit ? 1 : -1);
  const fingering::HandrixOptions h = make_handrix_options(fingering);
  render::HudInfo hud{p.score.title.empty() ? (source.empty() ? "built-in piece" : source) : p.score.title,
                      fingering.skill, fingering.method == fingering::Method::kWindow ? h.lookahead : 0,
                      fingering::to_string(fingering.method), v.duration_s};
  try {
    // Hands mode: the hands performed again as the frames reach them; ideal: PerformanceFrames
    // poses the plan itself.
    std::unique_ptr<StreamedHands> streamed;
    const ik::MotionSequence* hands = nullptr;
    if (run.performance.mode == PerformanceMode::kHands) {
      streamed = std::make_unique<StreamedHands>(run, p);
      hands = streamed->hands();
    }
    const render::PerformanceFrames frames(p.score, p.plan, p.board, hands, p.performance.events, hud, outcomes,
                                           p.motion_options);
    const render::VideoStats st = streamed && hands ? render::render_video(frames.scene(), v,
                                                                           [&](double t, render::FrameInput& out) {
                                                                             streamed->reach(t);
                                                                             frames.frame(t, out);
                                                                           })
                                                    : render::render_performance_video(frames, v);
    std::cerr << "guitarist: wrote " << (v.output_path.empty() ? v.frames_dir : v.output_path) << " (" << st.frames
              << " frames " << v.width << "x" << v.height << " at " << v.fps << " fps, " << v.duration_s
              << " s, rendered in " << st.wall_s << " s: " << v.duration_s / st.wall_s << "x real time)\n";
  } catch (...) {
    if (!wav.empty()) std::remove(wav.c_str()), unregister_temporary(wav);
    throw;
  }
  if (!wav.empty()) std::remove(wav.c_str()), unregister_temporary(wav);
}

}  // namespace gtr::app
