#include <algorithm>
#include <cmath>
#include <numbers>

#include "motion_schedule.h"

namespace gtr::ik {

HandShifts plan_hand_shifts(const Score& score, const fingering::Plan& plan,
                            const std::vector<std::vector<std::size_t>>& events, const Scene& scene,
                            const Skeleton& skeleton, const MotionOptions& o) {
  HandShifts out;
  MinJerkTrack<glm::dvec2>& hand = out.hand;
  const std::size_t n_notes = std::min(score.notes.size(), plan.notes.size());
  // Where the hand is at t on the shifts planned so far.
  auto at = [&](double t, double& fret, double& blend) {
    const glm::dvec2 h = hand.at(t, hand.front().from);
    fret = h.x;
    blend = h.y;
  };
  double cur_fret = -1.0, cur_blend = 0.5, prev_onset = -1e9;
  std::vector<double>& event_arrival = out.event_arrival;
  event_arrival.assign(events.size(), -1e9);
  double fret_arrival = -1e9;  // when the hand last arrived at (or will arrive at) its fret
  // An event's hand position (0: open strings only) and the highest and lowest strings it stops.
  auto event_hand = [&](std::size_t e, int& hp, int& s_hi, int& s_lo) {
    hp = 0, s_hi = 7, s_lo = 0;
    for (std::size_t idx : events[e]) {
      if (idx >= n_notes) continue;
      const auto& f = plan.notes[idx];
      if (f.fret <= 0) continue;
      if (hp == 0) hp = std::max(1, f.hand_position);
      s_hi = std::min(s_hi, f.string);
      s_lo = std::max(s_lo, f.string);
    }
  };
  // Events in one position within palm_group_s of the first (a grace note, a rolled chord): the hand
  // is placed for all of them at the first, as the palm is (plan_palm): nothing moves in between.
  int group_hp = 0;
  double group_end = -1e9;
  for (std::size_t e = 0; e < events.size(); ++e) {
    const double onset = score.notes[events[e][0]].onset_s;
    int hp, s_hi, s_lo;
    event_hand(e, hp, s_hi, s_lo);
    // Open strings only: the hand is not needed for them (its fingers are off the strings), so it
    // stays put and may leave for the next fretted note as soon as the last fretted one is plucked,
    // not after the open strings (it waited: canonico 32.7 s, fret 1 -> 8 with 0.9 s free came 125 ms late).
    if (hp == 0) continue;
    if (hp == group_hp && onset <= group_end + 1e-9) {
      event_arrival[e] = fret_arrival;
      prev_onset = onset;
      continue;
    }
    group_hp = 0;
    for (std::size_t e2 = e + 1;
         e2 < events.size() && score.notes[events[e2][0]].onset_s <= onset + o.palm_group_s + 1e-9; ++e2) {
      int hp2, hi2, lo2;
      event_hand(e2, hp2, hi2, lo2);
      if (hp2 == 0) continue;
      if (hp2 != hp) break;
      s_hi = std::min(s_hi, hi2), s_lo = std::max(s_lo, lo2);
      group_hp = hp, group_end = onset + o.palm_group_s;
    }
    const double blend = std::clamp((s_hi + s_lo - 2) / 10.0, 0.0, 1.0);
    if (cur_fret < 0) {
      cur_fret = hp;
      cur_blend = blend;
      hand.add({-1e9, -1e9, {cur_fret, cur_blend}, {cur_fret, cur_blend}});
    } else if (hp != cur_fret || std::abs(blend - cur_blend) > 1e-9) {
      const double T0 = o.limits.shift_duration_s(scene.fret_y_mm(hp) - scene.fret_y_mm(cur_fret));
      double arrive = onset - o.press_lead_s - std::max(0.0, o.press_s - o.press_during_shift_s);
      // The previous event's notes are plucked before the hand leaves.
      const double earliest = std::max(prev_onset + 0.02, hand.back().t0 + 1e-6);
      double start = std::max(arrive - T0, earliest);
      // Still on the way to the previous target then (a late shift): change course from where the
      // hand is rather than queueing behind it, so one late shift does not make every later one late.
      double f0 = cur_fret, b0 = cur_blend;
      if (start < hand.back().t1) at(start, f0, b0);
      const double d = std::abs(scene.fret_y_mm(hp) - scene.fret_y_mm(f0));
      // The wrist's flexion follows the blend: keep it under ~70 % of the wrist's top speed too.
      const HandPlacement& hpl = scene.hands();
      const double flex_rad =
          std::abs(blend - b0) * std::abs(hpl.low_strings_deg - hpl.high_strings_deg) * std::numbers::pi / 180.0;
      const double wrist_speed = skeleton.joint(joint_index(Side::kLeft, kWrist)).max_speed_rad_s;
      const double T = std::max(o.limits.shift_duration_s(d), kMinJerkPeakSpeed * flex_rad / (0.7 * wrist_speed));
      start = std::max(arrive - T, earliest);
      if (start < hand.back().t1) at(start, f0, b0);
      arrive = start + T;  // late when start was held back: the fingers will press late
      hand.add({start, arrive, {f0, b0}, {static_cast<double>(hp), blend}});
      // A change of the wrist's blend alone does not hold the fingers back: they follow it.
      if (std::abs(f0 - hp) > 1e-6) fret_arrival = arrive;
      cur_fret = hp;
      cur_blend = blend;
    }
    event_arrival[e] = fret_arrival;
    prev_onset = onset;
  }
  if (hand.empty()) hand.add({-1e9, -1e9, {1.0, 0.5}, {1.0, 0.5}});
  return out;
}

}  // namespace gtr::ik
