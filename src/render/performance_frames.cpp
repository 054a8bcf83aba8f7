#include "gtr/render/performance_frames.h"

namespace gtr::render {

PerformanceFrames::PerformanceFrames(const Score& score, const fingering::Plan& plan, const Fretboard& board, const ik::Motion* motion,
                                     std::vector<SoundEvent> sounded, HudInfo hud, std::vector<int> outcomes,
                                     const ik::MotionOptions& motion_options)
    : owned_(motion ? nullptr : std::make_unique<ik::Motion>(score, plan, board, ik::Anthropometry{}, motion_options)),
      motion_(motion ? motion : owned_.get()),
      view_(score, plan, board, std::move(sounded), std::move(hud)) {
  if (!outcomes.empty()) view_.set_outcomes(std::move(outcomes));
}

void PerformanceFrames::frame(double t, FrameInput& out) const {
  view_.build(t, out);
  const ik::MotionFrame mf = motion_->pose(t);
  add_guitarist(motion_->scene(), mf.state, motion_->options().fingertip_radius_mm, out);
}

}  // namespace gtr::render
