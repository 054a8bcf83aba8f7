// The held fingers' planes (see PlanePlan and Press::plane_track in motion_schedule.h), planned
// after the palm: run by Motion::Motion, reading the motion's own pose of the hand as it plans.
#include <algorithm>
#include <vector>

#include "motion_schedule.h"

namespace gtr::ik {

void plan_held_planes(Motion& m) {
  // A held finger keeps the plane it came down in (Press::plane_on) while the palm stays. When the
  // hand or the palm moves on during the hold (for another finger's note), that plane no longer
  // passes through the press point: the fingertip was dragged off its string (dyens, Tango en skai
  // at 25.17 s: 17.7 mm, the palm placed for the little finger's new note). So the plane follows the
  // one through the press point, no faster than 70 % of the abduction's top speed (the plane through
  // a point near the knuckle's axis turns at v / rho: followed exactly, it would turn too fast).
  constexpr double kStep = 0.005;
  // Whether any key of a list (sorted by t0) moves within (a, b): the keys starting before b, walked
  // back while the latest end among them (a running maximum: ends need not be sorted) is past a.
  // A binary search and a few steps per press, not a scan of every key (linear in the piece).
  auto overlaps = [](const auto& keys, const std::vector<double>& max_end, double a, double b) {
    auto k = static_cast<std::size_t>(
        std::lower_bound(keys.begin(), keys.end(), b, [](const auto& key, double v) { return key.t0 < v; }) -
        keys.begin());
    for (; k > 0 && max_end[k - 1] > a; --k)
      if (keys[k - 1].t1 > a) return true;
    return false;
  };
  auto running_max_end = [](const auto& keys) {
    std::vector<double> ends(keys.size());
    double top = -1e300;
    for (std::size_t i = 0; i < keys.size(); ++i) ends[i] = top = std::max(top, keys[i].t1);
    return ends;
  };
  const auto& palm_keys = m.s_->palm[static_cast<std::size_t>(Side::kLeft)].keys();
  const auto& hand_keys = m.s_->hand.keys();
  const std::vector<double> palm_end = running_max_end(palm_keys), hand_end = running_max_end(hand_keys);
  auto moves_during = [&](double a, double b) {
    return overlaps(palm_keys, palm_end, a, b) || overlaps(hand_keys, hand_end, a, b);
  };
  for (int f = 1; f < kFingers; ++f) {
    const double max_step = 0.7 * m.skeleton_.joint(finger_joint(Side::kLeft, f, 0)).max_speed_rad_s * kStep;
    for (Press& p : m.s_->presses[static_cast<std::size_t>(f)]) {
      if (p.release_start <= p.pressed_at || !moves_during(p.pressed_at, p.release_start)) continue;
      double q = p.plane_on;
      p.plane_track.emplace_back(p.pressed_at, q);
      for (double t = p.pressed_at + kStep;; t += kStep) {
        const double at = std::min(t, p.release_start);
        const double exact = m.plane_through_press(f, p, at);
        const double step = max_step * (at - p.plane_track.back().first) / kStep;
        q += std::clamp(exact - q, -step, step);
        p.plane_track.emplace_back(at, q);
        if (at >= p.release_start) break;
      }
    }
  }
}

}  // namespace gtr::ik
