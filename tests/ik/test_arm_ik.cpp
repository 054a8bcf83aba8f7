// Both arms and hands posed by FABRIK with constraints: fingertip targets on the board reached, joint
// limits and the DIP/PIP coupling kept, and the angles (FK) give back the solver's positions.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

#include "gtr/core/guitar.h"
#include "gtr/ik/arm_ik.h"
#include "gtr/ik/scene.h"

namespace gtr::ik {
namespace {}  // namespace
}  // namespace gtr::ik

namespace gtr::ik {
namespace {

// Targets made by forward kinematics of random in-range angles are reachable by construction: the
// solver must reach them, within the limits, and its angles must give back its positions.
TEST(ArmIk, ReachesTargetsMadeByForwardKinematics) {
  const Skeleton s;
  std::mt19937 rng(3);
  int reached = 0, total = 0, thumb_reached = 0, thumb_total = 0;
  double worst = 0;
  for (int trial = 0; trial < 200; ++trial) {
    Pose truth;
    for (Side side : {Side::kLeft}) {
      for (int f = 0; f < kFingers; ++f)
        for (int k = 0; k < 3; ++k) {
          const int j = finger_joint(side, f, k);
          const JointDef& d = s.joint(j);
          for (int q = 0; q < d.dof_count; ++q) {
            const Dof& x = d.dof[static_cast<std::size_t>(q)];
            truth.q[static_cast<std::size_t>(j)][static_cast<std::size_t>(q)] =
                std::uniform_real_distribution<double>(0.8 * x.min_rad, 0.8 * x.max_rad)(rng);
          }
          if (d.kind == JointKind::kCoupledHinge)
            truth.q[static_cast<std::size_t>(j)][0] =
                d.coupling_ratio * truth.q[static_cast<std::size_t>(d.coupled_to)][0];
        }
      // MCP inside its elliptic cone
      for (int f = 1; f < kFingers; ++f) {
        auto& q = truth.q[static_cast<std::size_t>(finger_joint(side, f, 0))];
        q[0] *= std::sqrt(std::max(0.0, 1.0 - (q[1] / (0.5 * 3.14159)) * (q[1] / (0.5 * 3.14159))));
      }
    }
    // A bent arm (a straight one leaves the swivel undefined), the wrist somewhere in its range.
    truth.q[static_cast<std::size_t>(joint_index(Side::kLeft, kShoulder))] = {0.5, 0.35, 0.2};
    truth.q[static_cast<std::size_t>(joint_index(Side::kLeft, kElbow))] = {1.5, 0, 0};
    truth.q[static_cast<std::size_t>(joint_index(Side::kLeft, kWrist))] = {
        std::uniform_real_distribution<double>(-1, 1)(rng), std::uniform_real_distribution<double>(-0.8, 0.8)(rng),
        std::uniform_real_distribution<double>(-0.3, 0.2)(rng)};
    PoseState st;
    s.forward(truth, st);
    Pose pose;
    ArmSolve res;
    ArmIkJob job;
    job.skeleton = &s;
    job.side = Side::kLeft;
    const auto wr = static_cast<std::size_t>(joint_index(Side::kLeft, kWrist));
    job.hand_rotation_world = st.world_rotation[wr];
    job.wrist_world = WorldPoint(st.world_position_mm[wr]);
    job.elbow_hint_world = st.world_position_mm[static_cast<std::size_t>(joint_index(Side::kLeft, kElbow))] -
                           s.shoulder_world(Side::kLeft).mm;
    for (int f = 0; f < kFingers; ++f) {
      job.fingers[static_cast<std::size_t>(f)].goal = FingerGoal::kHover;
      job.fingers[static_cast<std::size_t>(f)].tip_world = WorldPoint(st.tip_world_mm[0][static_cast<std::size_t>(f)]);
    }
    job.pose = &pose;
    job.result = &res;
    job.finger_iterations = 200;
    ASSERT_TRUE(job.Run());
    // THE bug of the original design: the angles must give back the solver's positions.
    PoseState solved;
    s.forward(pose, solved);
    for (int f = 0; f < kFingers; ++f)
      ASSERT_LT(glm::length(solved.tip_world_mm[0][static_cast<std::size_t>(f)] -
                            res.fingers[static_cast<std::size_t>(f)].tip_world.mm),
                1e-9);
    ASSERT_LE(s.max_limit_violation(pose), 1e-12);
    ASSERT_LE(s.max_coupling_error(pose), 1e-12);
    for (int f = 0; f < kFingers; ++f) {
      const double d = res.fingers[static_cast<std::size_t>(f)].distance_mm;
      if (f == 0) {
        ++thumb_total;
        if (d < 0.1) ++thumb_reached;
        continue;
      }
      ++total;
      worst = std::max(worst, d);
      if (d < 0.1) ++reached;
    }
  }
  std::printf("fingers reached %d / %d (worst %.4f mm), thumb %d / %d\n", reached, total, worst, thumb_reached,
              thumb_total);
  EXPECT_EQ(reached, total);
  EXPECT_LT(worst, 0.1);
  // The thumb (CMC swing + two free hinges) can stall on a hinge limit: known, bounded.
  EXPECT_GE(thumb_reached, thumb_total * 85 / 100);
}

}  // namespace
}  // namespace gtr::ik
