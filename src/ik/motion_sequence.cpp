#include "gtr/ik/motion_sequence.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <utility>

namespace gtr::ik {

void MotionSequence::add(double from_s, std::shared_ptr<const Motion> motion) {
  if (!motion) throw std::invalid_argument("MotionSequence::add: no motion");
  if (!segments_.empty()) {
    if (segments_.back().motion == motion) return;
    if (!(from_s > segments_.back().from_s)) throw std::invalid_argument("MotionSequence::add: segments out of order");
  }
  duration_s_ = std::max(duration_s_, motion->duration_s());
  segments_.push_back({from_s, std::move(motion)});
}

void MotionSequence::drop_before(double t) {
  auto it =
      std::upper_bound(segments_.begin(), segments_.end(), t, [](double v, const Segment& s) { return v < s.from_s; });
  if (it - segments_.begin() > 1) segments_.erase(segments_.begin(), it - 1), dropped_ = true;
}

const Motion& MotionSequence::at(double t) const {
  auto it =
      std::upper_bound(segments_.begin(), segments_.end(), t, [](double v, const Segment& s) { return v < s.from_s; });
  return *(it == segments_.begin() ? it : it - 1)->motion;
}

std::vector<MotionSequence::Target> MotionSequence::fret_targets() const {
  std::vector<Target> out;
  for (std::size_t k = 0; k < segments_.size(); ++k) fret_targets(k, out);
  return out;
}

void MotionSequence::fret_targets(std::size_t k, std::vector<Target>& out) const {
  const double to = k + 1 < segments_.size() ? segments_[k + 1].from_s : std::numeric_limits<double>::infinity();
  const auto& targets = segments_[k].motion->fret_targets();
  for (std::size_t i = 0; i < targets.size(); ++i)
    if (targets[i].onset_s >= segments_[k].from_s && targets[i].onset_s < to)
      out.push_back({segments_[k].motion.get(), i});
}

MotionSequence::SeamSpeed MotionSequence::seam_speed(double dt) const {
  SeamSpeed out;
  MotionFrame before, after, own_before, own_after;
  for (std::size_t k = 1; k < segments_.size(); ++k) {
    ++out.seams;
    const double seam = segments_[k].from_s;
    const Motion& last = *segments_[k - 1].motion;
    const Motion& m = *segments_[k].motion;
    const Skeleton& s = m.skeleton();
    last.pose(seam - dt, before);
    own_before = before;
    const double end = std::max(m.lead_in_end_s(), seam + dt);
    for (double t = seam; t < end + dt; t += dt) {
      m.pose(t, after);
      if (t == seam)
        last.pose(t, own_after);  // into the seam: the last motion's own step
      else
        m.own_pose(t, own_after);
      for (int j = 0; j < kJoints; ++j)
        for (int q = 0; q < s.joint(j).dof_count; ++q) {
          if (!(s.joint(j).max_speed_rad_s > 0.0)) continue;
          const auto J = static_cast<std::size_t>(j), Q = static_cast<std::size_t>(q);
          const double step = std::abs(after.pose.q[J][Q] - before.pose.q[J][Q]) / dt / s.joint(j).max_speed_rad_s;
          const double own =
              std::abs(own_after.pose.q[J][Q] - own_before.pose.q[J][Q]) / dt / s.joint(j).max_speed_rad_s;
          if (step > out.ratio) out.ratio = step, out.time_s = t, out.joint = j, out.dof = q;
          out.added_ratio = std::max(out.added_ratio, step - own);
        }
      for (std::size_t side = 0; side < 2; ++side)
        for (std::size_t f = 0; f < kFingers; ++f)
          out.tip_mm_s = std::max(
              out.tip_mm_s, glm::length(after.state.tip_world_mm[side][f] - before.state.tip_world_mm[side][f]) / dt);
      std::swap(before, after);
      if (t == seam)
        m.own_pose(t, own_before);
      else
        std::swap(own_before, own_after);
    }
  }
  return out;
}

}  // namespace gtr::ik
