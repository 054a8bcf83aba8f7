#include "gtr/render/performance_frames.h"

namespace gtr::render {

PerformanceFrames::PerformanceFrames(const Score& score, const fingering::Plan& plan, const Fretboard& board,
                                     const ik::MotionSequence* hands, std::vector<SoundEvent> sounded, HudInfo hud,
                                     std::vector<int> outcomes, const ik::MotionOptions& motion_options)
    : owned_(hands ? nullptr
                   : std::make_unique<ik::MotionSequence>(
                         std::make_shared<const ik::Motion>(score, plan, board, ik::Anthropometry{}, motion_options))),
      motion_(hands ? hands : owned_.get()),
      view_(score, plan, board, std::move(sounded), std::move(hud)) {
  if (!outcomes.empty()) view_.set_outcomes(std::move(outcomes));
}

void PerformanceFrames::frame(double t, FrameInput& out) const {
  view_.build(t, out);
  const ik::MotionFrame mf = motion_->pose(t);
  add_guitarist(motion_->scene(), mf.state, motion_->options().fingertip_radius_mm, out);
}

}  // namespace gtr::render
