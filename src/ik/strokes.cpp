#include <algorithm>
#include <functional>

#include "motion_schedule.h"

namespace gtr::ik {

std::array<std::vector<Stroke>, 4> plan_strokes(const Score& score, const fingering::Plan& plan,
                                                const std::vector<std::vector<std::size_t>>& events,
                                                const Fretboard& board, const Scene& scene, const MotionOptions& o) {
  std::array<std::vector<Stroke>, 4> strokes;
  const std::size_t n_notes = std::min(score.notes.size(), plan.notes.size());
  const double py = scene.pluck_y_mm();
  for (const auto& ev : events) {
    const double onset = score.notes[ev[0]].onset_s;
    std::vector<int> thumb, treble;
    std::array<int, 4> treble_finger_count{};
    for (std::size_t idx : ev) {
      if (idx >= n_notes) continue;
      const auto& f = plan.notes[idx];
      if (f.pluck == fingering::PluckFinger::kThumb) {
        thumb.push_back(f.string);
      } else {
        treble.push_back(f.string);
        const int k = f.pluck == fingering::PluckFinger::kIndex    ? 1
                      : f.pluck == fingering::PluckFinger::kMiddle ? 2
                                                                   : 3;
        ++treble_finger_count[static_cast<std::size_t>(k)];
      }
    }
    std::vector<std::pair<int, std::vector<int>>> groups;  // (finger, strings in crossing order)
    if (!thumb.empty()) {
      std::sort(thumb.begin(), thumb.end(), std::greater<>());  // the thumb moves toward string 1
      groups.push_back({0, thumb});
    }
    if (!treble.empty()) {
      const bool distinct = *std::max_element(treble_finger_count.begin(), treble_finger_count.end()) <= 1;
      if (distinct) {
        for (std::size_t idx : ev) {
          if (idx >= n_notes) continue;
          const auto& f = plan.notes[idx];
          if (f.pluck == fingering::PluckFinger::kThumb) continue;
          const int k = f.pluck == fingering::PluckFinger::kIndex    ? 1
                        : f.pluck == fingering::PluckFinger::kMiddle ? 2
                                                                     : 3;
          groups.push_back({k, {f.string}});
        }
      } else {
        std::sort(treble.begin(), treble.end(), std::greater<>());  // i on the lowest treble string
        for (std::size_t k = 0; k < treble.size(); ++k) {
          const int finger = static_cast<int>(std::min<std::size_t>(k, 2)) + 1;
          if (k < 3)
            groups.push_back({finger, {treble[k]}});
          else
            groups.back().second.insert(groups.back().second.begin(), treble[k]);
        }
        for (auto& g : groups)
          if (g.first > 0) std::sort(g.second.begin(), g.second.end());  // i m a move toward string 6
      }
    }
    for (auto& [finger, strings] : groups) {
      Stroke s{};
      s.onset = onset;
      s.finger = finger;
      s.y = finger == 0 ? py - 20.0 : py;
      s.z = scene.string_height_mm(s.y);
      const double dir = finger == 0 ? 1.0 : -1.0;  // thumb toward string 1 (+x), fingers toward string 6
      const double A = o.stroke_half_width_mm;
      s.x0 = board.string_x_mm(strings.front(), s.y) - dir * A;
      s.x1 = board.string_x_mm(strings.back(), s.y) + dir * A;
      s.string_count = static_cast<int>(std::min<std::size_t>(strings.size(), kStrings));
      std::array<double, kStrings> tau{};
      for (int j = 0; j < s.string_count; ++j) {
        s.strings[static_cast<std::size_t>(j)] = strings[static_cast<std::size_t>(j)];
        const double xs = board.string_x_mm(strings[static_cast<std::size_t>(j)], s.y);
        tau[static_cast<std::size_t>(j)] = min_jerk_inverse((xs - s.x0) / (s.x1 - s.x0));
      }
      double T = o.stroke_s;
      if (s.string_count > 1) {
        const double span = tau[static_cast<std::size_t>(s.string_count - 1)] - tau[0];
        T = std::max(T, (s.string_count - 1) * o.strum_spread_s / span);
      }
      s.start = onset - tau[0] * T;  // the first string is crossed at the onset
      s.end = s.start + T;
      for (int j = 0; j < s.string_count; ++j)
        s.cross_time[static_cast<std::size_t>(j)] = s.start + tau[static_cast<std::size_t>(j)] * T;
      strokes[static_cast<std::size_t>(finger)].push_back(s);
    }
  }
  for (auto& list : strokes)
    std::stable_sort(list.begin(), list.end(), [](const Stroke& a, const Stroke& b) { return a.start < b.start; });

  return strokes;
}

}  // namespace gtr::ik
