#include "gtr/core/hand_limits.h"

#include <cmath>

namespace gtr {

double min_jerk_inverse(double s) {
  double lo = 0.0, hi = 1.0;
  for (int i = 0; i < 50; ++i) {
    const double mid = 0.5 * (lo + hi);
    (min_jerk(mid) < s ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

double min_jerk_duration_s(double distance, double max_speed, double max_accel, double min_s) {
  const double d = std::abs(distance);
  return std::max({min_s, kMinJerkPeakSpeed * d / max_speed, std::sqrt(kMinJerkPeakAccel * d / max_accel)});
}

double HandLimits::finger_travel_s(double distance_mm) const {
  return std::clamp(kMinJerkPeakSpeed * std::abs(distance_mm) / finger_speed_mm_s, finger_travel_min_s,
                    finger_travel_max_s);
}

}  // namespace gtr
