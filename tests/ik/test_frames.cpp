// Frames, transforms and the skeleton's forward kinematics: the world <-> fretboard <-> local round
// trips, and the anatomical sign conventions of the joints.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>
#include <type_traits>

#include "gtr/ik/frames.h"
#include "gtr/ik/skeleton.h"

namespace gtr::ik {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

void expect_near(const glm::dvec3& a, const glm::dvec3& b, double tol) {
  EXPECT_NEAR(a.x, b.x, tol);
  EXPECT_NEAR(a.y, b.y, tol);
  EXPECT_NEAR(a.z, b.z, tol);
}

// A wrong frame must not compile: a transform only accepts points of its source frame.
template <class T, class P>
concept Accepts = requires(const T& t, const P& p) {
  t(p);
};
static_assert(Accepts<WorldFromFretboard, FretboardPoint>);
static_assert(!Accepts<WorldFromFretboard, WorldPoint>);
static_assert(!Accepts<WorldFromLocal, FretboardPoint>);
static_assert(
    std::is_same_v<decltype(std::declval<WorldFromFretboard>().inverse()), Transform<FretboardFrame, WorldFrame>>);

TEST(Frames, RoundTripWorldFretboardLocal) {
  // A transform with a reflection (det -1), like the guitar's left-handed fretboard frame.
  WorldFromFretboard wf;
  wf.linear = glm::dmat3(glm::dvec3(0, -1, 0), glm::dvec3(-1, 0, 0), glm::dvec3(0, 0, 1));
  wf.translation_mm = {300, 1000, 250};
  EXPECT_NEAR(glm::determinant(wf.linear), -1.0, 1e-12);
  WorldFromLocal wl;
  wl.linear = axis_angle(glm::normalize(glm::dvec3(1, 2, 3)), 0.7);
  wl.translation_mm = {10, 20, 30};
  const auto lf = wl.inverse() * wf;  // local <- fretboard
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-500, 500);
  for (int i = 0; i < 100; ++i) {
    const FretboardPoint p(u(rng), u(rng), u(rng));
    const WorldPoint w = wf(p);
    const LocalPoint l = lf(p);
    expect_near(wf.inverse()(w).mm, p.mm, 1e-9);
    expect_near(wl(l).mm, w.mm, 1e-9);
    expect_near((wf.inverse() * wl)(l).mm, p.mm, 1e-9);
  }
}

TEST(Frames, EulerAndAxisDecompositionsRoundTrip) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.4, 1.4);
  for (int i = 0; i < 200; ++i) {
    const double a = u(rng), b = u(rng), c = u(rng);
    const glm::dvec3 e = to_euler_zxy(euler_zxy(a, b, c));
    EXPECT_NEAR(e.x, a, 1e-9);
    EXPECT_NEAR(e.y, b, 1e-9);
    EXPECT_NEAR(e.z, c, 1e-9);
    const glm::dvec3 a0(-1, 0, 0), a1(0, 0, 1), a2(0, -1, 0);  // the left shoulder's axes
    const glm::dmat3 r = axis_angle(a0, a) * axis_angle(a1, b) * axis_angle(a2, c);
    const glm::dvec3 q = decompose_three_axes(r, a0, a1, a2);
    EXPECT_NEAR(q.x, a, 1e-9);
    EXPECT_NEAR(q.y, b, 1e-9);
    EXPECT_NEAR(q.z, c, 1e-9);
  }
}

TEST(Skeleton, SegmentLengthsFollowHandLength) {
  const Skeleton s({.hand_length_mm = 190.0});
  const JointDef& pip = s.joint(finger_joint(Side::kLeft, 2, 1));
  EXPECT_NEAR(glm::length(pip.offset_mm), 0.277 * 190.0, 1e-9);  // middle proximal phalanx
  const Skeleton big({.hand_length_mm = 209.0});
  EXPECT_NEAR(glm::length(big.joint(finger_joint(Side::kLeft, 2, 1)).offset_mm), 0.277 * 209.0, 1e-9);
  // Wrist to the middle fingertip at rest is about the hand length.
  PoseState st;
  s.forward(s.rest_pose(), st);
  const double hand = glm::length(st.tip_world_mm[0][2] -
                                  st.world_position_mm[static_cast<std::size_t>(joint_index(Side::kLeft, kWrist))]);
  EXPECT_NEAR(hand, 190.0, 0.1 * 190.0);
}

TEST(Skeleton, AnatomicalSignsAreMirroredBetweenArms) {
  const Skeleton s;
  for (Side side : {Side::kLeft, Side::kRight}) {
    const double lateral = side == Side::kLeft ? 1.0 : -1.0;
    Pose p;
    PoseState st;
    const auto sh = static_cast<std::size_t>(joint_index(side, kShoulder));
    const auto el = static_cast<std::size_t>(joint_index(side, kElbow));
    const auto wr = static_cast<std::size_t>(joint_index(side, kWrist));
    p.q[sh][0] = 90 * kDeg;  // flexion: arm forward
    s.forward(p, st);
    EXPECT_GT(st.world_position_mm[el].z - st.world_position_mm[sh].z,
              0.9 * glm::length(s.joint(static_cast<int>(el)).offset_mm));
    p = {};
    p.q[sh][1] = 90 * kDeg;  // abduction: arm out sideways
    s.forward(p, st);
    EXPECT_GT(lateral * (st.world_position_mm[el].x - st.world_position_mm[sh].x),
              0.9 * glm::length(s.joint(static_cast<int>(el)).offset_mm));
    p = {};
    p.q[el][0] = 90 * kDeg;  // elbow flexion: forearm forward
    p.q[sh][2] = 45 * kDeg;  // internal rotation: the bent forearm turns toward the belly
    s.forward(p, st);
    EXPECT_GT(st.world_position_mm[wr].z - st.world_position_mm[el].z,
              0.5 * glm::length(s.joint(static_cast<int>(wr)).offset_mm));
    EXPECT_LT(lateral * (st.world_position_mm[wr].x - st.world_position_mm[el].x),
              -0.5 * glm::length(s.joint(static_cast<int>(wr)).offset_mm));
    p = {};
    const auto mcp = static_cast<std::size_t>(finger_joint(side, 1, 0));
    p.q[mcp][1] = 90 * kDeg;  // index MCP flexion: toward the palm (forward at rest)
    s.forward(p, st);
    EXPECT_GT(st.tip_world_mm[static_cast<std::size_t>(side)][1].z - st.world_position_mm[mcp].z, 40.0);
  }
}

TEST(Skeleton, PosedChainWorldLocalRoundTrip) {
  // Every joint's local frame: a point fixed in joint j's frame lands where FK puts it.
  const Skeleton s;
  Pose p;
  std::mt19937 rng(11);
  for (int j = 1; j < kJoints; ++j)
    for (int k = 0; k < s.joint(j).dof_count; ++k) {
      const Dof& d = s.joint(j).dof[static_cast<std::size_t>(k)];
      p.q[static_cast<std::size_t>(j)][static_cast<std::size_t>(k)] =
          std::uniform_real_distribution<double>(d.min_rad, d.max_rad)(rng);
    }
  PoseState st;
  s.forward(p, st);
  for (int j = 1; j < kJoints; ++j) {
    const JointDef& d = s.joint(j);
    if (d.parent <= 0) continue;
    // The joint's origin, seen from its parent's local frame, is its rest offset.
    const WorldFromLocal parent = s.world_from_local(st, d.parent);
    expect_near(parent(LocalPoint(d.offset_mm)).mm, st.world_position_mm[static_cast<std::size_t>(j)], 1e-9);
    expect_near(parent.inverse()(WorldPoint(st.world_position_mm[static_cast<std::size_t>(j)])).mm, d.offset_mm, 1e-9);
  }
  EXPECT_LE(s.max_limit_violation(p), 0.0);
}

}  // namespace
}  // namespace gtr::ik
