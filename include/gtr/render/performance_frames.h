// One performance as a sequence of frames, for the video job and the `play` window alike: the
// pose comes from the hands' motions (ik::MotionSequence: the stream's windows, the same objects
// perform and the BVH export use), the rest from PerformanceView. build once, then frame(t) for
// any t.
#pragma once

#include <memory>
#include <vector>

#include "gtr/ik/motion.h"
#include "gtr/ik/motion_sequence.h"
#include "gtr/render/frame_builder.h"
#include "gtr/render/video.h"

namespace gtr::render {

class PerformanceFrames {
 public:
  // `hands` may be null (e.g. the ideal performance): one motion is built from score, plan and
  // board with `motion_options`. `outcomes`: per score note +1 hit, -1 missed (the perform stage's
  // verdict); empty = matched from `sounded`. score, plan, board and hands must outlive this object.
  PerformanceFrames(const Score& score, const fingering::Plan& plan, const Fretboard& board,
                    const ik::MotionSequence* hands, std::vector<SoundEvent> sounded, HudInfo hud,
                    std::vector<int> outcomes = {}, const ik::MotionOptions& motion_options = {});

  const ik::Scene& scene() const { return motion_->scene(); }
  const ik::MotionSequence& hands() const { return *motion_; }
  const PerformanceView& view() const { return view_; }
  PerformanceView& view() { return view_; }  // streaming: add_sounded, set_outcomes
  // Everything drawn at time t (seconds).
  void frame(double t_s, FrameInput& out) const;

 private:
  std::unique_ptr<ik::MotionSequence> owned_;
  const ik::MotionSequence* motion_;
  PerformanceView view_;
};

// The whole video of a performance: frames 0 .. ceil(duration * fps) - 1 through render_video.
inline VideoStats render_performance_video(const PerformanceFrames& frames, const VideoOptions& options) {
  return render_video(frames.scene(), options, [&](double t, FrameInput& out) { frames.frame(t, out); });
}

}  // namespace gtr::render
