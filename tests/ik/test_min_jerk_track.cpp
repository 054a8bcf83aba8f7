// ik::MinJerkTrack: the one keyed-track lookup of the motion's schedules.
#include <gtest/gtest.h>

#include <glm/glm.hpp>

#include "gtr/ik/min_jerk_track.h"

namespace gtr::ik {
namespace {

TEST(MinJerkTrack, HoldsBeforeFollowsTheKeyInForceAndStaysAtItsEnd) {
  MinJerkTrack<double> track;
  EXPECT_EQ(track.key_at(0.0), nullptr);
  EXPECT_EQ(track.at(0.0, 7.0), 7.0);
  track.add({1.0, 2.0, 0.0, 10.0});
  track.add({3.0, 3.0, 10.0, 4.0});      // no duration: at its end at once
  EXPECT_EQ(track.at(0.5, -1.0), -1.0);  // before the first key
  EXPECT_EQ(track.at(1.0, -1.0), 0.0);
  EXPECT_EQ(track.at(1.5, -1.0), 5.0);   // min_jerk(1/2) = 1/2 exactly
  EXPECT_EQ(track.at(2.5, -1.0), 10.0);  // past its end, before the next
  EXPECT_EQ(track.at(3.0, -1.0), 4.0);
  EXPECT_EQ(track.at(99.0, -1.0), 4.0);
  ASSERT_NE(track.key_at(2.5), nullptr);
  EXPECT_EQ(track.key_at(2.5)->t0, 1.0);
  EXPECT_EQ(track.after(1.0)->t0, 3.0);
  EXPECT_EQ(track.after(3.0), track.keys().end());
  // On the minimum-jerk path in between.
  EXPECT_DOUBLE_EQ(track.at(1.25, 0.0), 10.0 * min_jerk(0.25));
}

TEST(MinJerkTrack, InterpolatesVectorsAndJointArraysComponentByComponent) {
  MinJerkTrack<glm::dvec2> hand;
  hand.add({0.0, 1.0, {1.0, 0.0}, {5.0, 1.0}});
  const glm::dvec2 h = hand.at(0.5, {});
  EXPECT_EQ(h.x, 3.0);
  EXPECT_EQ(h.y, 0.5);
  MinJerkTrack<std::array<double, 4>> joints;
  joints.add({0.0, 2.0, {0.0, 1.0, 2.0, 3.0}, {4.0, 1.0, 0.0, -3.0}});
  const auto q = joints.at(1.0, {});
  EXPECT_EQ(q[0], 2.0);
  EXPECT_EQ(q[1], 1.0);
  EXPECT_EQ(q[2], 1.0);
  EXPECT_EQ(q[3], 0.0);
}

}  // namespace
}  // namespace gtr::ik
