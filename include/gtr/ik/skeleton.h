// The seated guitarist's skeleton: a fixed chest, both arms from the shoulders, five fingers per hand.
//
// Joints and degrees of freedom (per arm; the right arm is the left one mirrored in the body's
// sagittal plane, with the same anatomical sign conventions):
//   shoulder  3  flexion(+)/extension, abduction(+)/adduction, internal(+)/external rotation
//   elbow     1  flexion
//   wrist     3  forearm pronation(+)/supination (the twist: kinematically the same rotation about the
//                forearm's axis wherever along it it is placed), flexion(+)/extension, radial(+)/ulnar
//                deviation
//   fingers   MCP 2 (abduction toward the thumb(+), flexion), PIP 1, DIP 1 coupled: DIP = 2/3 PIP
//   thumb     CMC 2 (abduction, flexion), MCP 1, IP 1
// Segment lengths are Buchholz, Armstrong & Goldstein (1992) ratios of hand length (wrist crease to
// the middle fingertip); arm lengths are Drillis & Contini ratios of stature, itself estimated from
// hand length (hand = 0.108 stature). Joint ranges are clinical norms (AAOS): see skeleton.cpp.
// Joint speed limits (JointDef::max_speed_rad_s, per DoF), by joint class — what a hand does in
// playing, well below the ballistic ceilings (a finger snap turns at up to ~7,800 deg/s, Acharya,
// Mongeau & Bhamla, J. R. Soc. Interface 2021; a pitcher's elbow ~2,500 deg/s):
//   shoulder 400, elbow 600, wrist 700 deg/s  (arm and hand shifts: peak hand speed ~1.5 m/s)
//   fretting fingers and thumb 1,400 / 1,000 deg/s  (placing: a fingertip transit of ~1 m/s peak)
//   plucking fingers and thumb 2,000 deg/s  (a pluck is a flick: 40-60 deg within 40-50 ms on a
//     minimum-jerk profile peaks at 1.875 x the mean, ~1,500-2,800 deg/s)
//
// Kinematic convention (the one BVH uses, so export is a copy): at the rest pose (anatomical
// position: arms hanging, palms forward, fingers straight) every joint's local frame is aligned with
// the world axes. Each joint has an offset from its parent (mm, parent's local frame) and a local
// rotation R_j(q) = product of rotations about its DoF axes (given in the joint's rest frame):
//   G_j = G_parent * R_j(q),  P_j = P_parent + G_parent * offset_j.
// World positions and rotations in this header are in the world frame of frames.h.
#pragma once

#include <array>
#include <glm/glm.hpp>
#include <string>

#include "gtr/ik/frames.h"

namespace gtr::ik {

enum class Side : int { kLeft = 0, kRight = 1 };  // right-handed player: left frets, right plucks

inline constexpr int kFingers = 5;  // 0 thumb, 1 index, 2 middle, 3 ring, 4 little

// Joint slots of one arm.
enum ArmJoint : int {
  kShoulder = 0,
  kElbow,
  kWrist,
  kFirstFingerJoint,  // finger f, segment k (0..2) is kFirstFingerJoint + 3 f + k
  kArmJoints = kFirstFingerJoint + 3 * kFingers
};
inline constexpr int kJoints = 1 + 2 * kArmJoints;  // chest + two arms

constexpr int joint_index(Side side, int arm_joint) { return 1 + static_cast<int>(side) * kArmJoints + arm_joint; }
// finger 0 (thumb): k = 0 CMC, 1 MCP, 2 IP; fingers 1..4: k = 0 MCP, 1 PIP, 2 DIP.
constexpr int finger_joint(Side side, int finger, int k) {
  return joint_index(side, kFirstFingerJoint + 3 * finger + k);
}

enum class JointKind {
  kFixed,         // no DoF (the chest)
  kEuler3,        // R = R(a0,q0) R(a1,q1) R(a2,q2), axes orthonormal
  kSwing2,        // R = R(a0,q0) R(a1,q1), a0 = +-(a1 x bone), bone the rest direction to the child
  kHinge,         // R = R(a0,q0), a0 perpendicular to the bone
  kCoupledHinge,  // a hinge whose angle is ratio * (angle of joint `coupled_to`)
};

struct Dof {
  glm::dvec3 axis{1, 0, 0};  // unit, joint's rest frame (= world axes at rest)
  double min_rad = 0.0, max_rad = 0.0;
  const char* name = "";
};

struct JointDef {
  std::string name;         // BVH joint name, e.g. "LeftIndexPIP"
  int parent = -1;          // index into the joint list; -1 for the chest
  glm::dvec3 offset_mm{0};  // from the parent joint, in the parent's rest frame
  JointKind kind = JointKind::kFixed;
  int dof_count = 0;
  std::array<Dof, 3> dof{};
  glm::dvec3 bone_dir{0, -1, 0};  // unit rest direction toward the next joint of its chain (own frame)
  double bone_length_mm = 0.0;    // to the next joint of its chain (or the fingertip)
  bool has_tip = false;           // the last joint of a finger: an end site at bone_dir * bone_length
  int coupled_to = -1;            // kCoupledHinge: the joint whose angle drives this one
  double coupling_ratio = 0.0;
  double max_speed_rad_s = 0.0;  // fastest a human turns this joint (per DoF)
};

// Joint angles (radians), up to three per joint in the order of JointDef::dof.
struct Pose {
  std::array<std::array<double, 3>, kJoints> q{};
};

// Forward kinematics of a Pose: world rotations and positions of every joint and fingertip.
struct PoseState {
  std::array<glm::dmat3, kJoints> world_rotation{};
  std::array<glm::dvec3, kJoints> world_position_mm{};
  std::array<std::array<glm::dvec3, kFingers>, 2> tip_world_mm{};  // [side][finger]
};

struct Anthropometry {
  double hand_length_mm = 190.0;  // wrist crease to the middle fingertip
  double seat_height_mm = 450.0;  // classical: seated, left foot on a footstool
  double stature_mm() const { return hand_length_mm / 0.108; }
};

class Skeleton {
 public:
  explicit Skeleton(const Anthropometry& body = {});

  const Anthropometry& body() const { return body_; }
  const JointDef& joint(int j) const { return joints_[static_cast<std::size_t>(j)]; }
  const std::array<JointDef, kJoints>& joints() const { return joints_; }
  glm::dvec3 chest_world_mm() const { return chest_world_mm_; }
  WorldPoint shoulder_world(Side side) const;

  // The local rotation of joint j for angles q (coupled joints use their own q[0], which a valid
  // pose keeps at ratio * driver).
  glm::dmat3 local_rotation(int j, const std::array<double, 3>& q) const;
  void forward(const Pose& pose, PoseState& out) const;

  // world <- joint j's local frame at this pose (the conversion the original design lacked).
  WorldFromLocal world_from_local(const PoseState& state, int j) const;

  // All DoFs zero: the anatomical rest pose (what a BVH HIERARCHY describes).
  Pose rest_pose() const { return Pose{}; }
  // Fingers flexed a third of their range (the design's idle hand); arms at rest.
  void relax_fingers(Pose& pose, Side side) const;

  // Largest violation of a joint range in the pose (radians; 0 when all within), and the coupling
  // error |DIP - 2/3 PIP| (radians).
  double max_limit_violation(const Pose& pose) const;
  double max_coupling_error(const Pose& pose) const;

 private:
  Anthropometry body_;
  glm::dvec3 chest_world_mm_{0.0};
  std::array<JointDef, kJoints> joints_{};
};

// Rotation about a unit axis (right-hand rule), as a column-major glm matrix.
glm::dmat3 axis_angle(const glm::dvec3& unit_axis, double angle_rad);
// R = Rz(z) Rx(x) Ry(y) (BVH channel order "Zrotation Xrotation Yrotation"), and its inverse map.
glm::dmat3 euler_zxy(double z_rad, double x_rad, double y_rad);
glm::dvec3 to_euler_zxy(const glm::dmat3& r);  // returns (z, x, y) radians
// Angles (q0,q1,q2) with R = R(a0,q0) R(a1,q1) R(a2,q2) for orthonormal axes a0,a1,a2.
glm::dvec3 decompose_three_axes(const glm::dmat3& r, const glm::dvec3& a0, const glm::dvec3& a1, const glm::dvec3& a2);

}  // namespace gtr::ik
