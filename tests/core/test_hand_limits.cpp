// The minimum-jerk law and the hand's limits (gtr/core/hand_limits.h): what the fingering's
// optimiser, the offline motion and the live hands all time a move by.
#include <gtest/gtest.h>

#include <cmath>

#include "gtr/core/hand_limits.h"

namespace gtr {
namespace {

TEST(MinJerk, StartsAndEndsAtRestAndCrossesHalfwayAtTheMidpoint) {
  EXPECT_EQ(min_jerk(0.0), 0.0);
  EXPECT_EQ(min_jerk(1.0), 1.0);
  EXPECT_EQ(min_jerk(0.5), 0.5);   // exactly: a stroke crosses its string at its midpoint
  EXPECT_EQ(min_jerk(-1.0), 0.0);  // clamped
  EXPECT_EQ(min_jerk(2.0), 1.0);
  // Zero velocity at both ends, monotone between.
  const double h = 1e-6;
  EXPECT_LT(min_jerk(h) / h, 1e-9);
  EXPECT_LT((1.0 - min_jerk(1.0 - h)) / h, 1e-9);
  for (int i = 1; i <= 100; ++i) EXPECT_GT(min_jerk(i / 100.0), min_jerk((i - 1) / 100.0));
}

TEST(MinJerk, PeaksAtTheSpeedAndAccelerationFactorsTheDurationsUse) {
  // Sampled: the peak of s'(u) is 1.875 (at u = 1/2), of |s''(u)| 5.774 (at u = 1/2 -+ sqrt(3)/6).
  double v = 0.0, a = 0.0;
  const double h = 1e-4;
  for (double u = h; u < 1.0 - h; u += h) {
    v = std::max(v, (min_jerk(u + h) - min_jerk(u - h)) / (2 * h));
    a = std::max(a, std::abs(min_jerk(u + h) - 2 * min_jerk(u) + min_jerk(u - h)) / (h * h));
  }
  EXPECT_NEAR(v, kMinJerkPeakSpeed, 1e-6);
  EXPECT_NEAR(a, kMinJerkPeakAccel, 1e-3);
}

TEST(MinJerk, InverseUndoesIt) {
  for (double s : {0.0, 0.1, 0.25, 0.5, 0.9, 1.0}) EXPECT_NEAR(min_jerk(min_jerk_inverse(s)), s, 1e-12) << s;
  EXPECT_NEAR(min_jerk_inverse(0.5), 0.5, 1e-12);
}

TEST(HandLimits, AShiftIsTheFastestMoveWithinSpeedAndAcceleration) {
  HandLimits o;
  // Short moves are bounded below by min_shift_s and by the acceleration limit.
  EXPECT_DOUBLE_EQ(o.shift_duration_s(0.0), o.min_shift_s);
  const double d = 36.0;  // about one fret near the nut
  EXPECT_NEAR(o.shift_duration_s(d), std::sqrt(5.774 * d / o.hand_accel_mm_s2), 1e-12);
  // Long moves by the speed limit: 1.875 D / v for D large enough.
  o.hand_accel_mm_s2 = 1e9;
  o.min_shift_s = 0.0;
  EXPECT_NEAR(o.shift_duration_s(300.0), 1.875 * 300.0 / o.hand_speed_mm_s, 1e-12);
  EXPECT_DOUBLE_EQ(o.shift_duration_s(-300.0), o.shift_duration_s(300.0));
  // Whatever the duration, the move's peaks stay within the limits.
  const HandLimits def;
  for (double D : {1.0, 20.0, 70.0, 200.0, 400.0}) {
    const double T = def.shift_duration_s(D);
    EXPECT_LE(kMinJerkPeakSpeed * D / T, def.hand_speed_mm_s * (1 + 1e-12)) << D;
    EXPECT_LE(kMinJerkPeakAccel * D / (T * T), def.hand_accel_mm_s2 * (1 + 1e-12)) << D;
  }
}

TEST(HandLimits, AFingerTravelIsClampedAndAPalmMoveHasItsOwnLimits) {
  const HandLimits o;
  EXPECT_DOUBLE_EQ(o.finger_travel_s(0.0), o.finger_travel_min_s);
  EXPECT_DOUBLE_EQ(o.finger_travel_s(1e4), o.finger_travel_max_s);
  EXPECT_NEAR(o.finger_travel_s(-80.0), 1.875 * 80.0 / o.finger_speed_mm_s, 1e-12);
  EXPECT_DOUBLE_EQ(o.palm_move_s(0.0), o.min_palm_move_s);
  EXPECT_NEAR(o.palm_move_s(100.0),
              std::max(1.875 * 100.0 / o.palm_speed_mm_s, std::sqrt(5.774 * 100.0 / o.palm_accel_mm_s2)), 1e-12);
}

}  // namespace
}  // namespace gtr
