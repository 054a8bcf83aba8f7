#include "gtr/ik/motion_sequence.h"

#include <algorithm>
#include <stdexcept>

namespace gtr::ik {

void MotionSequence::add(double from_s, std::shared_ptr<const Motion> motion) {
  if (!motion) throw std::invalid_argument("MotionSequence::add: no motion");
  if (!segments_.empty()) {
    if (segments_.back().motion == motion) return;
    if (!(from_s > segments_.back().from_s)) throw std::invalid_argument("MotionSequence::add: segments out of order");
  }
  segments_.push_back({from_s, std::move(motion)});
}

void MotionSequence::drop_before(double t) {
  auto it = std::upper_bound(segments_.begin(), segments_.end(), t, [](double v, const Segment& s) { return v < s.from_s; });
  if (it - segments_.begin() > 1) segments_.erase(segments_.begin(), it - 1);
}

const Motion& MotionSequence::at(double t) const {
  auto it = std::upper_bound(segments_.begin(), segments_.end(), t, [](double v, const Segment& s) { return v < s.from_s; });
  return *(it == segments_.begin() ? it : it - 1)->motion;
}

double MotionSequence::duration_s() const {
  double d = 0.0;
  for (const Segment& s : segments_) d = std::max(d, s.motion->duration_s());
  return d;
}

std::vector<MotionSequence::Target> MotionSequence::fret_targets() const {
  std::vector<Target> out;
  for (std::size_t k = 0; k < segments_.size(); ++k) {
    const double to = k + 1 < segments_.size() ? segments_[k + 1].from_s : std::numeric_limits<double>::infinity();
    const auto& targets = segments_[k].motion->fret_targets();
    for (std::size_t i = 0; i < targets.size(); ++i)
      if (targets[i].onset_s >= segments_[k].from_s && targets[i].onset_s < to) out.push_back({segments_[k].motion.get(), i});
  }
  return out;
}

}  // namespace gtr::ik
