// The hand's human limits and the minimum-jerk law they are measured by: one home for what the
// fingering's optimiser believes (fingering::HandModel), what the offline hands do (ik::Motion) and
// what the live hands allow (perform::LiveHands), so that changing how fast the hand moves changes
// all three alike. Plain data and pure functions; any thread.
#pragma once

#include <algorithm>

namespace gtr {

// Minimum-jerk profile (Flash & Hogan 1985) over u in [0, 1] (clamped): s(0) = 0, s(1) = 1, zero
// velocity and acceleration at both ends; s(1/2) = 1/2 exactly, which puts a stroke's string
// crossing at its midpoint.
inline double min_jerk(double u) {
  u = std::clamp(u, 0.0, 1.0);
  return u * u * u * (10.0 + u * (-15.0 + 6.0 * u));
}
// The u at which min_jerk(u) = s (bisection, 50 halvings: it is monotone).
double min_jerk_inverse(double s);

// A minimum-jerk move of D over T peaks at kMinJerkPeakSpeed * D / T (speed) and at
// kMinJerkPeakAccel * D / T^2 (acceleration).
inline constexpr double kMinJerkPeakSpeed = 1.875;
inline constexpr double kMinJerkPeakAccel = 5.774;

// The fastest minimum-jerk move of `distance` (either sign) whose peak speed and acceleration stay
// within the limits, never shorter than `min_s`:
//   T = max(min_s, 1.875 |D| / max_speed, sqrt(5.774 |D| / max_accel)).
double min_jerk_duration_s(double distance, double max_speed, double max_accel, double min_s);

// How fast and how far a guitarist's hands move (lengths in mm, times in s).
struct HandLimits {
  // The fretting hand's shift along the neck.
  double hand_speed_mm_s = 1500.0;
  double hand_accel_mm_s2 = 40000.0;
  double min_shift_s = 0.060;
  // A fretting fingertip between two hover points: peak speed (the finger joints' limits: ~1000 mm/s
  // at a 60-80 mm lever is ~800-1000 deg/s), never quicker or slower than these.
  double finger_speed_mm_s = 1000.0;
  double finger_travel_min_s = 0.050;
  double finger_travel_max_s = 0.300;
  // The palm's (wrist's) correction planned where the fingers cannot reach from the hand's frame.
  double palm_speed_mm_s = 600.0;
  double palm_accel_mm_s2 = 20000.0;
  double min_palm_move_s = 0.040;
  // Along the neck, how far a fingertip stretches beyond its place in the hand (one finger per fret)
  // while the hand still moves: about half the first fret's width, more than a fret above the 12th.
  double finger_reach_mm = 20.0;

  // The fastest hand shift of `distance_mm` along the neck (either sign).
  double shift_duration_s(double distance_mm) const {
    return min_jerk_duration_s(distance_mm, hand_speed_mm_s, hand_accel_mm_s2, min_shift_s);
  }
  // A fretting fingertip's transit of `distance_mm` at finger_speed_mm_s peak, within
  // [finger_travel_min_s, finger_travel_max_s].
  double finger_travel_s(double distance_mm) const;
  // The fastest palm correction of `distance_mm`.
  double palm_move_s(double distance_mm) const {
    return min_jerk_duration_s(distance_mm, palm_speed_mm_s, palm_accel_mm_s2, min_palm_move_s);
  }
};

}  // namespace gtr
