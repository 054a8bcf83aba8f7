#include "gtr/ik/skeleton.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace gtr::ik {

namespace {

constexpr double deg(double d) { return d * std::numbers::pi / 180.0; }

// Rest-frame anatomical directions of the LEFT arm in the anatomical position (world axes).
const glm::dvec3 kDistal{0, -1, 0};  // down the arm, toward the fingertips
const glm::dvec3 kRadial{1, 0, 0};   // toward the thumb (lateral for the left arm)
const glm::dvec3 kPalmar{0, 0, 1};   // out of the palm (palms forward)

// Buchholz et al. (1992), segment lengths / hand length: metacarpal, proximal, middle, distal.
// The thumb has no middle phalanx: metacarpal, proximal, distal.
constexpr std::array<std::array<double, 4>, kFingers> kBuchholz{{
    {0.251, 0.196, 0.158, 0.0},
    {0.374, 0.265, 0.143, 0.097},
    {0.373, 0.277, 0.170, 0.108},
    {0.336, 0.259, 0.165, 0.107},
    {0.295, 0.206, 0.117, 0.093},
}};
// Where each MCP sits across the palm (toward the thumb, fraction of hand length): index to little
// about 0.32 L apart, the knuckle breadth (~0.45 L) less one finger width.
constexpr std::array<double, kFingers> kMcpRadial{0.0, 0.165, 0.055, -0.055, -0.160};
const char* kFingerNames[kFingers] = {"Thumb", "Index", "Middle", "Ring", "Little"};

// Mirror in the sagittal plane: positions flip x; rotation axes are pseudo-vectors and flip y, z,
// so a mirrored rotation by the same angle is the mirrored motion (same anatomical sign).
glm::dvec3 mirror_point(const glm::dvec3& p) { return {-p.x, p.y, p.z}; }
glm::dvec3 mirror_axis(const glm::dvec3& a) { return {a.x, -a.y, -a.z}; }

Dof dof(const glm::dvec3& axis, double lo_deg, double hi_deg, const char* name) {
  return Dof{glm::normalize(axis), deg(lo_deg), deg(hi_deg), name};
}

}  // namespace

glm::dmat3 axis_angle(const glm::dvec3& a, double angle) {
  const double c = std::cos(angle), s = std::sin(angle), t = 1.0 - c;
  // Column-major: m[col][row].
  glm::dmat3 m;
  m[0][0] = c + a.x * a.x * t;
  m[0][1] = a.y * a.x * t + a.z * s;
  m[0][2] = a.z * a.x * t - a.y * s;
  m[1][0] = a.x * a.y * t - a.z * s;
  m[1][1] = c + a.y * a.y * t;
  m[1][2] = a.z * a.y * t + a.x * s;
  m[2][0] = a.x * a.z * t + a.y * s;
  m[2][1] = a.y * a.z * t - a.x * s;
  m[2][2] = c + a.z * a.z * t;
  return m;
}

glm::dmat3 euler_zxy(double z, double x, double y) {
  return axis_angle({0, 0, 1}, z) * axis_angle({1, 0, 0}, x) * axis_angle({0, 1, 0}, y);
}

glm::dvec3 to_euler_zxy(const glm::dmat3& r) {
  // R = Rz(a) Rx(b) Ry(c): row 2 = (-cb sc, sb, cb cc), column 1 = (-sa cb, ca cb, sb).
  const double sb = std::clamp(r[1][2], -1.0, 1.0);
  const double b = std::asin(sb);
  double a, c;
  if (std::abs(sb) < 1.0 - 1e-12) {
    a = std::atan2(-r[1][0], r[1][1]);
    c = std::atan2(-r[0][2], r[2][2]);
  } else {  // gimbal lock: put everything into z
    a = std::atan2(r[0][1], r[0][0]);
    c = 0.0;
  }
  return {a, b, c};
}

glm::dvec3 decompose_three_axes(const glm::dmat3& r, const glm::dvec3& a0, const glm::dvec3& a1, const glm::dvec3& a2) {
  // With Q = [a0 a1 s*a2] proper, Q^T R Q = Rx(q0) Ry(q1) Rz(s*q2).
  const double s = glm::dot(glm::cross(a0, a1), a2) >= 0 ? 1.0 : -1.0;
  const glm::dmat3 q(a0, a1, s * a2);
  const glm::dmat3 m = glm::transpose(q) * r * q;
  // Rx(a) Ry(b) Rz(c): M02 = sb, M12 = -sa cb, M22 = ca cb, M01 = -cb sc, M00 = cb cc.
  const double sb = std::clamp(m[2][0], -1.0, 1.0);
  const double b = std::asin(sb);
  double a, c;
  if (std::abs(sb) < 1.0 - 1e-12) {
    a = std::atan2(-m[2][1], m[2][2]);
    c = std::atan2(-m[1][0], m[0][0]);
  } else {
    a = std::atan2(m[1][2], m[1][1]);
    c = 0.0;
  }
  return {a, b, s * c};
}

Skeleton::Skeleton(const Anthropometry& body) : body_(body) {
  const double L = body.hand_length_mm;
  const double H = body.stature_mm();
  // Seated: shoulder joint centres 0.30 H above the seat, 0.20 H apart (Drillis & Contini).
  chest_world_mm_ = {0.0, body.seat_height_mm + 0.30 * H, 0.0};
  const double half_shoulders = 0.10 * H, upper_arm = 0.186 * H, forearm = 0.146 * H;

  JointDef& chest = joints_[0];
  chest.name = "Chest";
  chest.kind = JointKind::kFixed;

  // The plucking fingers flick (see skeleton.h): faster than the fretting fingers place.
  constexpr double kPluckSpeedDeg = 2000.0;
  for (int s = 0; s < 2; ++s) {
    const Side side = static_cast<Side>(s);
    const bool right = side == Side::kRight;
    const std::string prefix = right ? "Right" : "Left";
    auto P = [&](glm::dvec3 p) { return right ? mirror_point(p) : p; };
    auto A = [&](glm::dvec3 a) { return right ? mirror_axis(a) : a; };
    auto at = [&](int arm_joint) -> JointDef& {
      return joints_[static_cast<std::size_t>(joint_index(side, arm_joint))];
    };

    JointDef& sh = at(kShoulder);
    sh.name = prefix + "Shoulder";
    sh.parent = 0;
    sh.offset_mm = P({half_shoulders, 0, 0});
    sh.kind = JointKind::kEuler3;
    sh.dof_count = 3;
    // Flexion swings the arm forward (about -x), abduction sideways away from the body (about +z
    // for the left arm), internal rotation turns a bent forearm toward the belly (about -y).
    sh.dof = {dof(A(-kRadial), -50, 180, "flexion"), dof(A(kPalmar), -30, 180, "abduction"),
              dof(A({0, -1, 0}), -90, 70, "internal_rotation")};
    sh.bone_dir = kDistal;
    sh.bone_length_mm = upper_arm;
    sh.max_speed_rad_s = deg(400);

    JointDef& el = at(kElbow);
    el.name = prefix + "Elbow";
    el.parent = joint_index(side, kShoulder);
    el.offset_mm = P(kDistal * upper_arm);
    el.kind = JointKind::kHinge;
    el.dof_count = 1;
    el.dof[0] = dof(A(-kRadial), 0, 150, "flexion");
    el.bone_dir = kDistal;
    el.bone_length_mm = forearm;
    el.max_speed_rad_s = deg(600);

    JointDef& wr = at(kWrist);
    wr.name = prefix + "Wrist";
    wr.parent = joint_index(side, kElbow);
    wr.offset_mm = P(kDistal * forearm);
    wr.kind = JointKind::kEuler3;
    wr.dof_count = 3;
    // Pronation of the left forearm turns the palm (+z) toward the body (-x): about -y.
    wr.dof = {dof(A({0, -1, 0}), -80, 80, "pronation"), dof(A(-kRadial), -70, 75, "flexion"),
              dof(A(kPalmar), -30, 20, "radial_deviation")};
    wr.bone_dir = kDistal;
    wr.bone_length_mm = kBuchholz[2][0] * L;
    wr.max_speed_rad_s = deg(700);

    for (int f = 0; f < kFingers; ++f) {
      const std::string fname = prefix + kFingerNames[f];
      const auto& seg = kBuchholz[static_cast<std::size_t>(f)];
      JointDef& j0 = at(kFirstFingerJoint + 3 * f);
      JointDef& j1 = at(kFirstFingerJoint + 3 * f + 1);
      JointDef& j2 = at(kFirstFingerJoint + 3 * f + 2);
      j0.parent = joint_index(side, kWrist);
      j1.parent = joint_index(side, kFirstFingerJoint + 3 * f);
      j2.parent = joint_index(side, kFirstFingerJoint + 3 * f + 1);
      if (f == 0) {
        // Thumb: CMC near the wrist on the radial, palmar side; at rest it points distal, radial
        // and palmar (half abducted).
        const glm::dvec3 cmc = kDistal * (0.06 * L) + kRadial * (0.09 * L) + kPalmar * (0.03 * L);
        const glm::dvec3 dir = glm::normalize(kDistal * 0.62 + kRadial * 0.55 + kPalmar * 0.56);
        // Flexion carries the thumb across the palm toward the little finger.
        glm::dvec3 flex_dir = -kRadial - glm::dot(-kRadial, dir) * dir;
        flex_dir = glm::normalize(flex_dir);
        const glm::dvec3 flex_axis = glm::normalize(glm::cross(dir, flex_dir));
        glm::dvec3 abd_axis = flex_dir;  // rotation about it swings the thumb off the palm
        if (glm::dot(glm::cross(abd_axis, dir), kPalmar) < 0) abd_axis = -abd_axis;
        j0.name = fname + "CMC";
        j0.offset_mm = P(cmc);
        j0.kind = JointKind::kSwing2;
        j0.dof_count = 2;
        j0.dof[0] = dof(A(abd_axis), -30, 40, "abduction");
        j0.dof[1] = dof(A(flex_axis), -20, 50, "flexion");
        j0.bone_dir = P(dir);
        j0.bone_length_mm = seg[0] * L;
        j1.name = fname + "MCP";
        j1.offset_mm = P(dir * seg[0] * L);
        j1.kind = JointKind::kHinge;
        j1.dof_count = 1;
        j1.dof[0] = dof(A(flex_axis), 0, 60, "flexion");
        j1.bone_dir = P(dir);
        j1.bone_length_mm = seg[1] * L;
        j2.name = fname + "IP";
        j2.offset_mm = P(dir * seg[1] * L);
        j2.kind = JointKind::kHinge;
        j2.dof_count = 1;
        j2.dof[0] = dof(A(flex_axis), -10, 80, "flexion");
        j2.bone_dir = P(dir);
        j2.bone_length_mm = seg[2] * L;
        j2.has_tip = true;
        for (JointDef* j : {&j0, &j1, &j2}) j->max_speed_rad_s = deg(right ? kPluckSpeedDeg : 1000);
        continue;
      }
      const double r = kMcpRadial[static_cast<std::size_t>(f)] * L;
      const double d = std::sqrt(seg[0] * seg[0] * L * L - r * r);
      j0.name = fname + "MCP";
      j0.offset_mm = P(kDistal * d + kRadial * r);
      j0.kind = JointKind::kSwing2;
      j0.dof_count = 2;
      j0.dof[0] = dof(A(kPalmar), -20, 20, "abduction");
      j0.dof[1] = dof(A(-kRadial), 0, 90, "flexion");
      j0.bone_length_mm = seg[1] * L;
      j1.name = fname + "PIP";
      j1.offset_mm = P(kDistal * seg[1] * L);
      j1.kind = JointKind::kHinge;
      j1.dof_count = 1;
      j1.dof[0] = dof(A(-kRadial), 0, 100, "flexion");
      j1.bone_length_mm = seg[2] * L;
      j2.name = fname + "DIP";
      j2.offset_mm = P(kDistal * seg[2] * L);
      j2.kind = JointKind::kCoupledHinge;
      j2.dof_count = 1;
      j2.dof[0] = dof(A(-kRadial), 0, 80, "flexion");
      j2.coupled_to = joint_index(side, kFirstFingerJoint + 3 * f + 1);
      j2.coupling_ratio = 2.0 / 3.0;
      j2.bone_length_mm = seg[3] * L;
      j2.has_tip = true;
      for (JointDef* j : {&j0, &j1, &j2}) {
        j->bone_dir = kDistal;
        j->max_speed_rad_s = deg(right ? kPluckSpeedDeg : 1400);
      }
    }
  }
}

WorldPoint Skeleton::shoulder_world(Side side) const {
  return WorldPoint(chest_world_mm_ + joint(joint_index(side, kShoulder)).offset_mm);
}

glm::dmat3 Skeleton::local_rotation(int j, const std::array<double, 3>& q) const {
  const JointDef& d = joint(j);
  glm::dmat3 r(1.0);
  for (int k = 0; k < d.dof_count; ++k)
    r = r * axis_angle(d.dof[static_cast<std::size_t>(k)].axis, q[static_cast<std::size_t>(k)]);
  return r;
}

void Skeleton::forward(const Pose& pose, PoseState& out) const {
  out.world_rotation[0] = glm::dmat3(1.0);
  out.world_position_mm[0] = chest_world_mm_;
  // Parents always precede their children in the list.
  for (int j = 1; j < kJoints; ++j) {
    const JointDef& d = joint(j);
    const auto p = static_cast<std::size_t>(d.parent);
    const auto js = static_cast<std::size_t>(j);
    out.world_position_mm[js] = out.world_position_mm[p] + out.world_rotation[p] * d.offset_mm;
    out.world_rotation[js] = out.world_rotation[p] * local_rotation(j, pose.q[js]);
  }
  for (int s = 0; s < 2; ++s)
    for (int f = 0; f < kFingers; ++f) {
      const auto j = static_cast<std::size_t>(finger_joint(static_cast<Side>(s), f, 2));
      const JointDef& d = joints_[j];
      out.tip_world_mm[static_cast<std::size_t>(s)][static_cast<std::size_t>(f)] =
          out.world_position_mm[j] + out.world_rotation[j] * (d.bone_dir * d.bone_length_mm);
    }
}

WorldFromLocal Skeleton::world_from_local(const PoseState& state, int j) const {
  WorldFromLocal t;
  t.linear = state.world_rotation[static_cast<std::size_t>(j)];
  t.translation_mm = state.world_position_mm[static_cast<std::size_t>(j)];
  return t;
}

void Skeleton::relax_fingers(Pose& pose, Side side) const {
  for (int f = 0; f < kFingers; ++f)
    for (int k = 0; k < 3; ++k) {
      const int j = finger_joint(side, f, k);
      const JointDef& d = joint(j);
      auto& q = pose.q[static_cast<std::size_t>(j)];
      q = {};
      if (d.kind == JointKind::kCoupledHinge) continue;
      // Flexion a third of the way through its range; abduction stays neutral.
      const int flex = d.dof_count - 1;
      const Dof& x = d.dof[static_cast<std::size_t>(flex)];
      q[static_cast<std::size_t>(flex)] = std::clamp(x.min_rad + (x.max_rad - x.min_rad) / 3.0, x.min_rad, x.max_rad);
      if (f == 0) q[static_cast<std::size_t>(flex)] = std::max(0.0, q[static_cast<std::size_t>(flex)]);
    }
  for (int f = 1; f < kFingers; ++f) {
    const auto dip = static_cast<std::size_t>(finger_joint(side, f, 2));
    const auto pip = static_cast<std::size_t>(finger_joint(side, f, 1));
    pose.q[dip][0] = joints_[dip].coupling_ratio * pose.q[pip][0];
  }
}

double Skeleton::max_limit_violation(const Pose& pose) const {
  double worst = 0.0;
  for (int j = 1; j < kJoints; ++j) {
    const JointDef& d = joint(j);
    for (int k = 0; k < d.dof_count; ++k) {
      const double q = pose.q[static_cast<std::size_t>(j)][static_cast<std::size_t>(k)];
      const Dof& x = d.dof[static_cast<std::size_t>(k)];
      worst = std::max({worst, x.min_rad - q, q - x.max_rad});
    }
  }
  return worst;
}

double Skeleton::max_coupling_error(const Pose& pose) const {
  double worst = 0.0;
  for (int j = 1; j < kJoints; ++j) {
    const JointDef& d = joint(j);
    if (d.kind != JointKind::kCoupledHinge) continue;
    worst = std::max(worst, std::abs(pose.q[static_cast<std::size_t>(j)][0] -
                                     d.coupling_ratio * pose.q[static_cast<std::size_t>(d.coupled_to)][0]));
  }
  return worst;
}

}  // namespace gtr::ik
