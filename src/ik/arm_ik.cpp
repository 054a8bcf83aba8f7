#include "gtr/ik/arm_ik.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "gtr/ik/fabrik.h"
#include "solve_memo.h"

namespace gtr::ik {

namespace {

constexpr double kFlatPipMax = 8.0 * std::numbers::pi / 180.0;  // a barre finger stays this straight

glm::dvec3 unit_or(const glm::dvec3& v, const glm::dvec3& fallback) {
  const double l = glm::length(v);
  return l > 1e-12 ? v / l : fallback;
}

double clampd(double v, double lo, double hi) { return std::min(std::max(v, lo), hi); }

// Aristidou & Lasenby's elliptic cone in (flexion, abduction) angle space: one quarter ellipse per
// quadrant with the range limits as semi-axes; a point outside is scaled back toward the rest
// direction onto the ellipse. A zero semi-axis (MCP extension 0) is a plain clamp.
void clamp_elliptic(double& flex, double& abd, const Dof& flex_dof, const Dof& abd_dof) {
  const double a = flex >= 0 ? flex_dof.max_rad : -flex_dof.min_rad;
  const double b = abd >= 0 ? abd_dof.max_rad : -abd_dof.min_rad;
  if (a <= 0 || b <= 0) {
    flex = clampd(flex, flex_dof.min_rad, flex_dof.max_rad);
    abd = clampd(abd, abd_dof.min_rad, abd_dof.max_rad);
    if (a <= 0 && b > 0) return;
    return;
  }
  const double s = (flex / a) * (flex / a) + (abd / b) * (abd / b);
  if (s > 1.0) {
    const double k = 1.0 / std::sqrt(s);
    flex *= k;
    abd *= k;
  }
}

// The abduction of a finger's plane toward a target at (vd, ve) in the palm (distal, radial
// components from the knuckle): the plane is the same for phi and phi + pi (a curled finger's tip can
// lie behind its knuckle), so the angle is taken modulo pi into [lo, lo + pi). Within the range
// [lo, hi] it is exact. Beyond (the target too far beside the knuckle for any plane in range to hold
// it), `continuous` false clamps to the nearer limit (the nearest plane, but it jumps from hi to lo
// where the target passes straight beside the knuckle); `continuous` true goes linearly from hi back
// to lo across the rest of the half turn instead (what the motion plans fingers' planes with).
double plane_angle(double vd, double ve, double lo, double hi, bool continuous) {
  constexpr double kPi = std::numbers::pi;
  if (!continuous) {
    const double phi = std::abs(vd) > 1e-12 ? std::atan(ve / vd) : (ve > 0 ? 1.0 : -1.0) * kPi / 2;
    return clampd(phi, lo, hi);
  }
  if (std::abs(vd) < 1e-12 && std::abs(ve) < 1e-12) return 0.0;
  double th = std::atan2(ve, vd);
  while (th < lo) th += kPi;
  while (th >= lo + kPi) th -= kPi;
  if (th <= hi) return th;
  return hi + (th - hi) * (lo - hi) / (lo + kPi - hi);
}

// Signed angle from unit a to b about unit axis n (both perpendicular to n).
double signed_angle(const glm::dvec3& a, const glm::dvec3& b, const glm::dvec3& n) {
  return std::atan2(glm::dot(glm::cross(a, b), n), glm::dot(a, b));
}

// The constraints of one finger chain [base (MCP or thumb CMC), middle, distal joint, tip], applied
// inside FABRIK's passes, and the world -> local conversion that turns the chain into joint angles.
// The backward pass is constrained forward kinematics: after it, the chain is exactly FK of q().
class FingerChainConstraint final : public FabrikConstraint {
 public:
  FingerChainConstraint(const Skeleton& s, Side side, int finger, const glm::dmat3& parent_rotation,
                        const glm::dvec3& base, bool flat, const double* fixed_plane_rad = nullptr)
      : g_(parent_rotation), base_(base), thumb_(finger == 0) {
    if (fixed_plane_rad) fixed_plane_ = true, fixed_plane_rad_ = *fixed_plane_rad;
    for (int k = 0; k < 3; ++k) j_[k] = &s.joint(finger_joint(side, finger, k));
    d_ = j_[0]->bone_dir;
    a0_ = j_[0]->dof[0].axis;  // abduction
    a1_ = j_[0]->dof[1].axis;  // flexion (also the hinge axis of the two distal joints)
    e2_ = glm::cross(a1_, d_);
    e3_ = glm::cross(a0_, d_);
    for (int k = 1; k < 3; ++k) {
      lo_[k] = j_[k]->dof[0].min_rad;
      hi_[k] = j_[k]->dof[0].max_rad;
    }
    if (!thumb_) {  // the DIP follows the PIP
      const double r = j_[2]->coupling_ratio;
      lo_[2] = r * lo_[1];
      hi_[2] = r * hi_[1];
    }
    if (flat) {
      hi_[1] = std::min(hi_[1], kFlatPipMax);
      if (!thumb_) hi_[2] = j_[2]->coupling_ratio * hi_[1];
    }
    normal_ = g_ * a1_;
  }

  double length(int k) const { return j_[k]->bone_length_mm; }

  // Chain positions for angles (abduction, flexion), middle, distal: the same FK as Skeleton.
  void place(const std::array<double, 4>& q, std::span<glm::dvec3> p) {
    q_ = q;
    const glm::dmat3 r0 = g_ * axis_angle(a0_, q[0]) * axis_angle(a1_, q[1]);
    normal_ = g_ * (axis_angle(a0_, q[0]) * a1_);
    glm::dvec3 b = r0 * d_;
    p[0] = base_;
    p[1] = p[0] + b * length(0);
    b = axis_angle(normal_, q[2]) * b;
    p[2] = p[1] + b * length(1);
    b = axis_angle(normal_, q[3]) * b;
    p[3] = p[2] + b * length(2);
  }

  void begin_iteration(std::span<glm::dvec3>, const glm::dvec3& target) override {
    target_ = target;
    if (fixed_plane_) {
      plane_ = clampd(fixed_plane_rad_, j_[0]->dof[0].min_rad, j_[0]->dof[0].max_rad);
      forward_normal_ = g_ * (axis_angle(a0_, plane_) * a1_);
      have_forward_normal_ = true;
      return;
    }
    // The finger's plane holds the base, the abduction axis and (within the abduction range) the target.
    const glm::dvec3 v = glm::transpose(g_) * (target - base_);
    if (glm::length(v - glm::dot(v, a0_) * a0_) < 1e-9) return;
    const double abd =
        plane_angle(glm::dot(v, d_), glm::dot(v, e3_), j_[0]->dof[0].min_rad, j_[0]->dof[0].max_rad, false);
    plane_ = abd;
    forward_normal_ = g_ * (axis_angle(a0_, abd) * a1_);
    have_forward_normal_ = true;
  }

  void forward(std::span<glm::dvec3> p, int i) override {
    const glm::dvec3 n = have_forward_normal_ ? forward_normal_ : normal_;
    const auto I = static_cast<std::size_t>(i);
    if (!thumb_ && i == 2) {
      // PIP-DIP-tip move as one rigid unit bent by the current PIP angle (DIP = 2/3 PIP): like a
      // bone, it is laid from the tip along the line toward the old PIP; the backward pass then
      // re-aims it at the target and so updates its bend.
      const glm::dvec3 t = p[3];
      glm::dvec3 old_pip = p[1] - glm::dot(p[1] - base_, n) * n;
      // Fingers only flex one way: a PIP on the wrong side of the base-target line would bend the
      // finger backward, be clamped straight and stay stuck there, so mirror it across that line.
      const glm::dvec3 line = unit_or(t - base_, bone_);
      if (glm::dot(glm::cross(old_pip - base_, t - old_pip), n) < 0.0) {
        const glm::dvec3 rel = old_pip - base_;
        old_pip = base_ + 2.0 * glm::dot(rel, line) * line - rel;
      }
      const glm::dvec3 back = unit_or(old_pip - t, -bone_);
      const double l2 = length(1), l3 = length(2);
      const double dip = q_[3];
      const double reach_len = std::sqrt(l2 * l2 + l3 * l3 + 2.0 * l2 * l3 * std::cos(dip));
      const double psi = std::atan2(l3 * std::sin(dip), l2 + l3 * std::cos(dip));
      forward_pip_ = t + back * reach_len;
      forward_psi_ = psi;
      const glm::dvec3 middle = axis_angle(n, -psi) * (-back);
      p[2] = forward_pip_ + middle * l2;
      have_forward_pip_ = true;
      return;
    }
    if (!thumb_ && i == 1 && have_forward_pip_) {
      p[1] = forward_pip_;
      have_forward_pip_ = false;
      return;
    }
    if (i >= 1) {
      // The chain base -> p[i] -> p[i+1] must turn the way the joints flex (see the PIP above).
      const glm::dvec3 line = unit_or(p[I + 1] - base_, bone_);
      if (glm::dot(glm::cross(p[I] - base_, p[I + 1] - p[I]), n) < 0.0) {
        const glm::dvec3 rel = p[I] - base_;
        p[I] = base_ + 2.0 * glm::dot(rel, line) * line - rel;
      }
    }
    // Into the finger's plane, keeping the bone length to the joint placed before it.
    glm::dvec3 w = p[I] - p[I + 1];
    w -= glm::dot(w, n) * n;
    w = unit_or(w, glm::normalize(p[I] - p[I + 1]));
    p[I] = p[I + 1] + w * length(i);
    if (i + 1 <= 2) {  // the hinge between bone i and bone i+1, seen from the child
      const glm::dvec3 bi = glm::normalize(p[I + 1] - p[I]);
      const glm::dvec3 bc = glm::normalize(p[I + 2] - p[I + 1]);
      const double a = signed_angle(bi, bc, n);
      const double c = clampd(a, lo_[i + 1], hi_[i + 1]);
      if (c != a) p[I] = p[I + 1] - (axis_angle(n, -c) * bc) * length(i);
    }
  }

  void backward(std::span<glm::dvec3> p, int i) override {
    const auto I = static_cast<std::size_t>(i);
    if (i == 0) {
      // Swing of the base joint, in the palm's local frame.
      const glm::dvec3 v = glm::transpose(g_) * unit_or(p[1] - p[0], g_ * d_);
      double flex = std::asin(clampd(glm::dot(v, e2_), -1.0, 1.0));
      double abd = std::atan2(glm::dot(v, e3_), glm::dot(v, d_));
      clamp_elliptic(flex, abd, j_[0]->dof[1], j_[0]->dof[0]);
      q_[0] = abd;
      q_[1] = flex;
      const glm::dmat3 ra = axis_angle(a0_, abd);
      normal_ = g_ * (ra * a1_);
      bone_ = g_ * (ra * axis_angle(a1_, flex) * d_);
      p[1] = p[0] + bone_ * length(0);
      return;
    }
    double angle;
    if (i == 2 && !thumb_) {
      angle = j_[2]->coupling_ratio * q_[2];  // DIP = 2/3 PIP, exactly
    } else if (i == 1 && !thumb_) {
      // The coupled PIP-DIP-tip unit aims its tip at the target (where the forward pass put the tip):
      // its middle bone is the unit's chord turned back by the unit's own bend.
      glm::dvec3 w = target_ - p[I];
      w -= glm::dot(w, normal_) * normal_;
      const glm::dvec3 middle = axis_angle(normal_, -forward_psi_) * unit_or(w, bone_);
      angle = clampd(signed_angle(bone_, middle, normal_), lo_[1], hi_[1]);
    } else {
      glm::dvec3 w = p[I + 1] - p[I];
      w -= glm::dot(w, normal_) * normal_;
      w = unit_or(w, bone_);
      angle = clampd(signed_angle(bone_, w, normal_), lo_[i], hi_[i]);
    }
    q_[static_cast<std::size_t>(i + 1)] = angle;
    bone_ = axis_angle(normal_, angle) * bone_;
    p[I + 1] = p[I] + bone_ * length(i);
  }

  // (abduction, flexion) of the base joint, then the two hinges.
  const std::array<double, 4>& q() const { return q_; }
  double plane() const { return plane_; }  // abduction of the last iteration's plane

 private:
  const JointDef* j_[3]{};
  glm::dmat3 g_;
  glm::dvec3 base_;
  bool thumb_;
  glm::dvec3 d_{}, a0_{}, a1_{}, e2_{}, e3_{};
  std::array<double, 3> lo_{}, hi_{};
  glm::dvec3 normal_{}, forward_normal_{}, bone_{};
  bool have_forward_normal_ = false;
  glm::dvec3 forward_pip_{};
  double forward_psi_ = 0.0;
  glm::dvec3 target_{};
  bool have_forward_pip_ = false;
  std::array<double, 4> q_{};
  bool fixed_plane_ = false;
  double fixed_plane_rad_ = 0.0, plane_ = 0.0;
};

struct ArmFrames {
  glm::dmat3 wrist_rotation{1.0};
  glm::dvec3 wrist_mm{0.0};
};

ArmFrames arm_fk(const Skeleton& s, Side side, const Pose& pose) {
  const int js = joint_index(side, kShoulder), je = joint_index(side, kElbow), jw = joint_index(side, kWrist);
  const glm::dvec3 ps = s.chest_world_mm() + s.joint(js).offset_mm;
  const glm::dmat3 gs = s.local_rotation(js, pose.q[static_cast<std::size_t>(js)]);
  const glm::dvec3 pe = ps + gs * s.joint(je).offset_mm;
  const glm::dmat3 ge = gs * s.local_rotation(je, pose.q[static_cast<std::size_t>(je)]);
  ArmFrames f;
  f.wrist_mm = pe + ge * s.joint(jw).offset_mm;
  f.wrist_rotation = ge * s.local_rotation(jw, pose.q[static_cast<std::size_t>(jw)]);
  return f;
}

std::array<double, 4> relaxed_finger(const Skeleton& s, Side side, int finger) {
  Pose p;
  s.relax_fingers(p, side);
  const auto& q0 = p.q[static_cast<std::size_t>(finger_joint(side, finger, 0))];
  return {q0[0], q0[1], p.q[static_cast<std::size_t>(finger_joint(side, finger, 1))][0],
          p.q[static_cast<std::size_t>(finger_joint(side, finger, 2))][0]};
}

void write_finger(Side side, int finger, const std::array<double, 4>& q, Pose& pose) {
  auto& q0 = pose.q[static_cast<std::size_t>(finger_joint(side, finger, 0))];
  q0 = {q[0], q[1], 0.0};
  pose.q[static_cast<std::size_t>(finger_joint(side, finger, 1))] = {q[2], 0.0, 0.0};
  pose.q[static_cast<std::size_t>(finger_joint(side, finger, 2))] = {q[3], 0.0, 0.0};
}

struct FingerOutcome {
  glm::dvec3 tip{0.0};
  glm::dvec3 base_proposal{0.0};  // the forward pass's base, for the palm centroid
  double distance = 0.0;
  double line_miss = 0.0;  // a flat finger with a line: its base from where the line wants it
  double plane = 0.0;      // abduction of the plane it was solved in
  int iterations = 0;
};

// The in-plane chain of the closed form: three links l1 l2 l3 at angles theta1, theta1 + theta2,
// theta1 + theta2 + theta3, theta3 = clamp(k theta2, lo3, hi3). Its MCP-tip distance squared and its
// derivative in theta2; both flexion sums stay below pi over the ranges used, so r^2 is monotone
// decreasing in theta2.
struct PlanarChain {
  double l1, l2, l3, k, lo3, hi3;
  double theta3(double t2) const { return clampd(k * t2, lo3, hi3); }
  double r2(double t2) const {
    const double t3 = theta3(t2);
    return l1 * l1 + l2 * l2 + l3 * l3 + 2 * l1 * l2 * std::cos(t2) + 2 * l1 * l3 * std::cos(t2 + t3) +
           2 * l2 * l3 * std::cos(t3);
  }
  double dr2(double t2) const {
    const double t3 = theta3(t2);
    const double k3 = (k * t2 > lo3 && k * t2 < hi3) ? k : 0.0;
    return -2 * l1 * l2 * std::sin(t2) - 2 * l1 * l3 * std::sin(t2 + t3) * (1 + k3) - 2 * l2 * l3 * std::sin(t3) * k3;
  }
  // theta2 in [lo2, hi2] with r2(theta2) = R2 (the nearest end when out of range): safeguarded Newton.
  double solve(double R2, double lo2, double hi2) const {
    double flo = r2(lo2) - R2, fhi = r2(hi2) - R2;  // decreasing: flo >= fhi
    if (flo <= 0) return lo2;
    if (fhi >= 0) return hi2;
    double a = lo2, b = hi2;
    // Start from the two-link estimate (l2 + l3 as one link).
    const double l23 = l2 + l3;
    double x = std::acos(clampd((R2 - l1 * l1 - l23 * l23) / (2 * l1 * l23), -1.0, 1.0));
    if (!(x > a && x < b)) x = 0.5 * (a + b);
    for (int it = 0; it < 30; ++it) {
      const double fx = r2(x) - R2;
      if (std::abs(fx) < 1e-9 * R2) break;
      (fx > 0 ? a : b) = x;
      const double d = dr2(x);
      double nx = d < 0 ? x - fx / d : 0.5 * (a + b);
      if (!(nx > a && nx < b)) nx = 0.5 * (a + b);
      if (std::abs(nx - x) < 1e-13) {
        x = nx;
        break;
      }
      x = nx;
    }
    return x;
  }
};

// Closed-form solve of one finger (see arm_ik.h): the angles (abduction, base flexion, middle,
// distal) that put the tip on `target` (world), or the nearest within the limits.
// `straight_within_mm` > 0 (a finger lying along a line): the finger stays straight while its base is
// within that much of its full length from the target (it points at the target and may fall short by
// up to that much) and bends only for what is left beyond: a continuous rule that keeps a barre's
// phalanges level instead of arching them to close the last fraction of a millimetre.
std::array<double, 4> closed_form_angles(const Skeleton& s, Side side, int f, const glm::dmat3& g,
                                         const glm::dvec3& base, const glm::dvec3& target, bool flat,
                                         double straight_within_mm, const double* fixed_plane_rad, double& plane_rad) {
  const JointDef& j0 = s.joint(finger_joint(side, f, 0));
  const JointDef& j1 = s.joint(finger_joint(side, f, 1));
  const JointDef& j2 = s.joint(finger_joint(side, f, 2));
  const glm::dvec3 d = j0.bone_dir, a0 = j0.dof[0].axis, a1 = j0.dof[1].axis;
  const glm::dvec3 e = glm::cross(a0, d);                    // abduction turns d toward e
  const glm::dvec3 q0 = glm::cross(a1, d);                   // flexion turns the bone toward q0 (parallel to a0)
  const glm::dvec3 v = glm::transpose(g) * (target - base);  // palm (wrist-local) frame
  const double vd = glm::dot(v, d), ve = glm::dot(v, e);
  const Dof& abd = j0.dof[0];
  const Dof& flex = j0.dof[1];
  // The plane through the target (plane_angle), or the one asked for.
  double phi = fixed_plane_rad ? clampd(*fixed_plane_rad, abd.min_rad, abd.max_rad)
                               : plane_angle(vd, ve, abd.min_rad, abd.max_rad, false);
  plane_rad = phi;
  const glm::dvec3 D = std::cos(phi) * d + std::sin(phi) * e;
  const double tx = glm::dot(v, D), ty = glm::dot(v, q0);
  const double R2 = tx * tx + ty * ty;
  const bool thumb = f == 0;
  const double l1 = j0.bone_length_mm, l2 = j1.bone_length_mm, l3 = j2.bone_length_mm;
  double hi2 = j1.dof[0].max_rad;
  if (flat) hi2 = std::min(hi2, kFlatPipMax);
  const double lo2 = j1.dof[0].min_rad;
  auto finish = [&](const PlanarChain& c, double t2, std::array<double, 4>& q, double& miss2) {
    const double t3 = c.theta3(t2);
    const double cx = l1 + l2 * std::cos(t2) + l3 * std::cos(t2 + t3), cy = l2 * std::sin(t2) + l3 * std::sin(t2 + t3);
    double t1 = std::atan2(ty, tx) - std::atan2(cy, cx);
    t1 = std::remainder(t1, 2.0 * std::numbers::pi);
    double p = phi;
    const double t1_free = t1;
    clamp_elliptic(t1, p, flex, abd);
    q = {p, t1, t2, t3};
    // How far the tip ends from the target (in-plane rotation error plus the radial one): for
    // choosing among thumb candidates only.
    const double r = std::sqrt(c.r2(t2));
    const double dang = t1 - t1_free;
    miss2 = (std::sqrt(R2) - r) * (std::sqrt(R2) - r) + 2 * R2 * (1 - std::cos(dang)) + (p - phi) * (p - phi) * R2;
  };
  if (!thumb) {
    const double k = j2.coupling_ratio;
    const PlanarChain c{l1, l2, l3, k, k * lo2, k * hi2};
    std::array<double, 4> q{};
    double miss2 = 0;
    double reach2 = R2;
    if (straight_within_mm > 0.0) {
      const double full = std::sqrt(c.r2(lo2));
      reach2 = std::min(std::sqrt(R2) + straight_within_mm, full);
      reach2 *= reach2;
    }
    finish(c, c.solve(reach2, lo2, hi2), q, miss2);
    return q;
  }
  // Thumb: IP = k MCP, k in [0, 2.2]; the k that reaches (or comes nearest), and among those that
  // reach, the one nearest k = 1. A fixed list of ratios tried in order would jump from one to the next
  // between two frames (the thumb's joints turning faster than a thumb can); minimising one cost over
  // k keeps the choice continuous as the target moves: grid, then golden section around the best.
  auto cost = [&](double k, std::array<double, 4>& q) {
    const PlanarChain c{l1, l2, l3, k, j2.dof[0].min_rad, j2.dof[0].max_rad};
    double miss2 = 0;
    finish(c, c.solve(R2, lo2, hi2), q, miss2);
    return miss2 + 1e-3 * (k - 1.0) * (k - 1.0);
  };
  constexpr double kLo = 0.0, kHi = 2.2;
  constexpr int kGrid = 11;
  std::array<double, 4> best{}, q{};
  double best_k = 1.0, best_cost = cost(1.0, best);
  for (int i = 0; i <= kGrid; ++i) {
    const double k = kLo + (kHi - kLo) * i / kGrid;
    const double c = cost(k, q);
    if (c < best_cost) best_cost = c, best_k = k, best = q;
  }
  const double step = (kHi - kLo) / kGrid;
  double a = std::max(kLo, best_k - step), b = std::min(kHi, best_k + step);
  constexpr double kPhi = 0.6180339887498949;
  double x1 = b - kPhi * (b - a), x2 = a + kPhi * (b - a);
  std::array<double, 4> q1{}, q2{};
  double c1 = cost(x1, q1), c2 = cost(x2, q2);
  for (int it = 0; it < 14; ++it) {
    if (c1 < c2) {
      b = x2, x2 = x1, c2 = c1, q2 = q1;
      x1 = b - kPhi * (b - a);
      c1 = cost(x1, q1);
    } else {
      a = x1, x1 = x2, c1 = c2, q1 = q2;
      x2 = a + kPhi * (b - a);
      c2 = cost(x2, q2);
    }
  }
  if (c1 < best_cost) best_cost = c1, best = q1;
  if (c2 < best_cost) best = q2;
  return best;
}

// A flat finger with a line (a barre): the straight finger lies on the line through its target, so
// its base belongs at target - line * (length of the finger); that is its palm proposal, and how far
// its base is from there counts as a miss too (a tip on its target with the finger across the
// strings at a slant presses the wrong frets).
void apply_line(const FingerTarget& t, const FingerChainConstraint& c, const glm::dvec3& base, FingerOutcome& out) {
  if (!t.flat || t.goal == FingerGoal::kRelaxed) return;
  const double l = glm::length(t.line_dir_world);
  if (l < 1e-9) return;
  const glm::dvec3 want = t.tip_world.mm - t.line_dir_world / l * (c.length(0) + c.length(1) + c.length(2));
  out.base_proposal = want;
  out.line_miss = glm::length(base - want);
}

// Solves one finger from the palm frame (rotation g, wrist position w); writes its angles.
FingerOutcome solve_finger(const ArmIkJob& job, int f, const glm::dmat3& g, const glm::dvec3& w) {
  const Skeleton& s = *job.skeleton;
  const FingerTarget& t = job.fingers[static_cast<std::size_t>(f)];
  const glm::dvec3 base = w + g * s.joint(finger_joint(job.side, f, 0)).offset_mm;
  const double* fixed_plane = t.fixed_plane ? &t.plane_abduction_rad : nullptr;
  FingerChainConstraint c(s, job.side, f, g, base, t.flat, fixed_plane);
  if (job.solver == FingerSolver::kClosedForm) {
    std::array<glm::dvec3, 4> p{};
    const bool on_line = t.flat && glm::length(t.line_dir_world) > 1e-9;
    double plane = 0.0;
    const std::array<double, 4> q =
        t.goal == FingerGoal::kRelaxed ? relaxed_finger(s, job.side, f)
                                       : closed_form_angles(s, job.side, f, g, base, t.tip_world.mm, t.flat,
                                                            on_line ? job.reach_tolerance_mm : 0.0, fixed_plane, plane);
    c.place(q, p);
    write_finger(job.side, f, q, *job.pose);
    FingerOutcome out;
    out.plane = t.goal == FingerGoal::kRelaxed ? q[0] : plane;
    out.tip = p[3];
    out.distance = t.goal == FingerGoal::kRelaxed ? 0.0 : glm::length(p[3] - t.tip_world.mm);
    out.base_proposal = base + (t.tip_world.mm - p[3]);  // the palm moved by the finger's miss
    apply_line(t, c, base, out);
    return out;
  }
  std::array<glm::dvec3, 4> p{};
  c.place(relaxed_finger(s, job.side, f), p);
  FingerOutcome out;
  if (t.goal != FingerGoal::kRelaxed) {
    const std::array<double, 3> lengths{c.length(0), c.length(1), c.length(2)};
    FabrikResult r;
    FabrikChainJob fab;
    fab.joints_mm = p;
    fab.lengths_mm = lengths;
    fab.target_mm = t.tip_world.mm;
    fab.tolerance_mm = job.tolerance_mm;
    fab.max_iterations = job.finger_iterations;
    fab.bend_hint_mm = g * s.joint(finger_joint(job.side, f, 0)).dof[0].axis;
    fab.constraint = &c;
    fab.result = &r;
    fab.Run();
    out.iterations = r.iterations;
    out.plane = c.plane();
    // The palm's proposal (the sub-base step of FABRIK with several end effectors): one more
    // forward pass from the target, without the base pinned, on the finger's solved shape. The
    // shape is first relaxed toward a third of its range so that a finger stretched toward an
    // unreachable target proposes a palm from which it reaches comfortably, not at full stretch.
    std::array<glm::dvec3, 4> fwd{};
    FingerChainConstraint shape(s, job.side, f, g, base, t.flat);
    std::array<double, 4> q = c.q();
    const std::array<double, 4> relaxed = relaxed_finger(s, job.side, f);
    for (int k = 1; k < 4; ++k)
      q[static_cast<std::size_t>(k)] = std::max(q[static_cast<std::size_t>(k)], relaxed[static_cast<std::size_t>(k)]);
    if (t.flat) q = c.q();
    shape.place(q, fwd);
    out.base_proposal = base + (t.tip_world.mm - fwd[3]);
  }
  // Angles -> positions through the same FK the skeleton uses, so the report is the real pose.
  c.place(c.q(), p);
  write_finger(job.side, f, c.q(), *job.pose);
  out.tip = p[3];
  out.distance = t.goal == FingerGoal::kRelaxed ? 0.0 : glm::length(p[3] - t.tip_world.mm);
  apply_line(t, c, base, out);
  return out;
}

}  // namespace

WorldPoint solve_arm(const Skeleton& s, Side side, const glm::dmat3& hand_rotation, const WorldPoint& wrist_target,
                     const glm::dvec3& elbow_hint, Pose& pose) {
  const int js = joint_index(side, kShoulder), je = joint_index(side, kElbow), jw = joint_index(side, kWrist);
  const JointDef& sh = s.joint(js);
  const JointDef& el = s.joint(je);
  const JointDef& wr = s.joint(jw);
  const double lu = glm::length(el.offset_mm), lf = glm::length(wr.offset_mm);
  const glm::dvec3 S = s.shoulder_world(side).mm;

  // FABRIK on shoulder-elbow-wrist from an elbow hanging along the hint (it fixes the swivel).
  std::array<glm::dvec3, 3> p{S, S + unit_or(elbow_hint, {0, -1, 0}) * lu, {}};
  p[2] = p[1] + unit_or(wrist_target.mm - p[1], {0, -1, 0}) * lf;
  const std::array<double, 2> lengths{lu, lf};
  FabrikResult r;
  FabrikChainJob fab;
  fab.joints_mm = p;
  fab.lengths_mm = lengths;
  fab.target_mm = wrist_target.mm;
  fab.tolerance_mm = 1e-4;
  fab.max_iterations = 32;
  fab.bend_hint_mm = elbow_hint;
  fab.result = &r;
  fab.Run();

  // World -> local: the shoulder's rotation carries the rest upper-arm direction onto u and the rest
  // elbow axis onto the normal of the arm's plane.
  const glm::dvec3 u = glm::normalize(p[1] - p[0]);
  const glm::dvec3 f = glm::normalize(p[2] - p[1]);
  const glm::dvec3 d0 = sh.bone_dir, a_el = el.dof[0].axis;
  glm::dvec3 n = glm::cross(u, f);
  if (glm::length(n) < 1e-6) {
    // A straight arm leaves the swivel free: take the rest elbow axis through the shortest
    // rotation from the rest upper-arm direction (no twist).
    const glm::dvec3 axis = glm::cross(d0, u);
    const double sa = glm::length(axis);
    n = sa > 1e-12 ? axis_angle(axis / sa, std::atan2(sa, glm::dot(d0, u))) * a_el : a_el;
    n -= glm::dot(n, u) * u;
  }
  n = glm::normalize(n);
  const glm::dmat3 rest(d0, a_el, glm::cross(d0, a_el));
  const glm::dmat3 world(u, n, glm::cross(u, n));
  const glm::dmat3 g_sh = world * glm::transpose(rest);
  glm::dvec3 qs = decompose_three_axes(g_sh, sh.dof[0].axis, sh.dof[1].axis, sh.dof[2].axis);
  auto& Qs = pose.q[static_cast<std::size_t>(js)];
  for (int k = 0; k < 3; ++k)
    Qs[static_cast<std::size_t>(k)] =
        clampd(qs[k], sh.dof[static_cast<std::size_t>(k)].min_rad, sh.dof[static_cast<std::size_t>(k)].max_rad);
  const double qe = clampd(signed_angle(u, f, n), el.dof[0].min_rad, el.dof[0].max_rad);
  pose.q[static_cast<std::size_t>(je)] = {qe, 0.0, 0.0};

  // The wrist's three angles meet the desired hand rotation from the (clamped) forearm.
  const glm::dmat3 g_forearm = s.local_rotation(js, Qs) * s.local_rotation(je, pose.q[static_cast<std::size_t>(je)]);
  const glm::dmat3 rem = glm::transpose(g_forearm) * hand_rotation;
  const glm::dvec3 qw = decompose_three_axes(rem, wr.dof[0].axis, wr.dof[1].axis, wr.dof[2].axis);
  auto& Qw = pose.q[static_cast<std::size_t>(jw)];
  for (int k = 0; k < 3; ++k)
    Qw[static_cast<std::size_t>(k)] =
        clampd(qw[k], wr.dof[static_cast<std::size_t>(k)].min_rad, wr.dof[static_cast<std::size_t>(k)].max_rad);
  return WorldPoint(arm_fk(s, side, pose).wrist_mm);
}

void wrist_frame(const Skeleton& s, Side side, const Pose& pose, glm::dmat3& rotation_world, glm::dvec3& wrist_world) {
  const ArmFrames f = arm_fk(s, side, pose);
  rotation_world = f.wrist_rotation;
  wrist_world = f.wrist_mm;
}

double finger_plane_rad(const Skeleton& s, Side side, int f, const glm::dmat3& g, const glm::dvec3& w,
                        const glm::dvec3& target, double behind_mm) {
  const JointDef& j0 = s.joint(finger_joint(side, f, 0));
  const glm::dvec3 d = j0.bone_dir, e = glm::cross(j0.dof[0].axis, d);
  const glm::dvec3 v = glm::transpose(g) * (target - (w + g * j0.offset_mm));
  return plane_angle(glm::dot(v, d) + behind_mm, glm::dot(v, e), j0.dof[0].min_rad, j0.dof[0].max_rad, true);
}

bool ArmIkJob::Validate() const {
  if (!skeleton || !pose || !result) return false;
  if (!(tolerance_mm > 0) || !(reach_tolerance_mm > 0) || finger_iterations < 1 || palm_iterations < 0) return false;
  const double det = glm::determinant(hand_rotation_world);
  if (!(std::abs(det - 1.0) < 1e-6)) return false;
  return std::isfinite(wrist_world.mm.x) && std::isfinite(wrist_world.mm.y) && std::isfinite(wrist_world.mm.z);
}

SolveMemo::SolveMemo(std::size_t capacity) : impl_(std::make_unique<Impl>(capacity)) {}
SolveMemo::~SolveMemo() = default;
std::size_t SolveMemo::hits() const { return impl_->runs.hits() + impl_->placements.hits(); }
std::size_t SolveMemo::misses() const { return impl_->runs.misses() + impl_->placements.misses(); }

bool ArmIkJob::Run() const {
  if (!Validate()) return false;
  if (!memo) return solve();
  // The solve reads the job, the chest and the skeleton and writes this arm's joints (every one of
  // them, whatever they were) and the result: the same bits in, the same joints and result out.
  MemoKey<SolveMemo::Impl::kRunWords> key;
  add_job(key, *this);
  for (const double q : pose->q[0]) key.add(q);
  key.add(skeleton->shoulder_world(side).mm);
  const auto first = static_cast<std::ptrdiff_t>(joint_index(side, 0));
  auto& runs = memo->impl().runs;
  if (const auto hit = runs.find(key)) {
    *result = hit->solve;
    std::copy(hit->joints.begin(), hit->joints.end(), pose->q.begin() + first);
    return true;
  }
  solve();
  SolveMemo::Impl::Run solved;
  solved.solve = *result;
  std::copy_n(pose->q.begin() + first, kArmJoints, solved.joints.begin());
  runs.put(key, solved);
  return true;
}

bool ArmIkJob::solve() const {
  ArmSolve& out = *result;
  out = {};
  solve_arm(*skeleton, side, hand_rotation_world, wrist_world, elbow_hint_world, *pose);
  ArmFrames fr = arm_fk(*skeleton, side, *pose);

  std::array<FingerOutcome, kFingers> o{};
  auto solve_all = [&] {
    bool all = true;
    for (int f = 0; f < kFingers; ++f) {
      o[static_cast<std::size_t>(f)] = solve_finger(*this, f, fr.wrist_rotation, fr.wrist_mm);
      if (fingers[static_cast<std::size_t>(f)].goal == FingerGoal::kPress &&
          fingers[static_cast<std::size_t>(f)].weight > 0.0 &&
          std::max(o[static_cast<std::size_t>(f)].distance, o[static_cast<std::size_t>(f)].line_miss) >
              reach_tolerance_mm)
        all = false;
    }
    return all;
  };
  bool reached = solve_all();
  glm::dvec3 wrist_target = wrist_world.mm;

  // The palm as sub-base: every pressing finger proposes where the palm should be; the wrist goes
  // to the centroid, the arm follows, the fingers reach again from there.
  while (!reached && out.palm_iterations < palm_iterations) {
    glm::dvec3 sum(0.0);
    double count = 0.0;
    for (int f = 0; f < kFingers; ++f) {
      const FingerTarget& t = fingers[static_cast<std::size_t>(f)];
      if (t.goal != FingerGoal::kPress || !(t.weight > 0.0)) continue;
      const glm::dvec3 offset = fr.wrist_rotation * skeleton->joint(finger_joint(side, f, 0)).offset_mm;
      sum += t.weight * (o[static_cast<std::size_t>(f)].base_proposal - offset);
      count += t.weight;
    }
    if (count <= 0.0) break;
    const glm::dvec3 centroid = sum / count;
    wrist_target = centroid;
    solve_arm(*skeleton, side, hand_rotation_world, WorldPoint(centroid), elbow_hint_world, *pose);
    fr = arm_fk(*skeleton, side, *pose);
    ++out.palm_iterations;
    reached = solve_all();
  }

  for (int f = 0; f < kFingers; ++f) {
    const auto F = static_cast<std::size_t>(f);
    out.fingers[F].tip_world = WorldPoint(o[F].tip);
    out.fingers[F].distance_mm = o[F].distance;
    out.fingers[F].line_miss_mm = o[F].line_miss;
    out.fingers[F].iterations = o[F].iterations;
    out.fingers[F].plane_abduction_rad = o[F].plane;
    out.fingers[F].reached = fingers[F].goal != FingerGoal::kRelaxed && o[F].distance <= reach_tolerance_mm;
  }
  out.wrist_world = WorldPoint(fr.wrist_mm);
  out.wrist_target_world = WorldPoint(wrist_target);
  out.wrist_error_mm = glm::length(fr.wrist_mm - wrist_target);
  out.palm_shift_mm = glm::length(wrist_target - wrist_world.mm);
  return true;
}

}  // namespace gtr::ik
