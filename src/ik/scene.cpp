#include "gtr/ik/scene.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "gtr/ik/arm_ik.h"

namespace gtr::ik {

namespace {
constexpr double deg(double d) { return d * std::numbers::pi / 180.0; }

// Rest-frame anatomical axes of each hand (see skeleton.h): distal, radial, palmar.
glm::dmat3 rest_axes(Side side) {
  const double radial = side == Side::kLeft ? 1.0 : -1.0;
  return glm::dmat3(glm::dvec3(0, -1, 0), glm::dvec3(radial, 0, 0), glm::dvec3(0, 0, 1));
}

glm::dvec3 knuckle_reference(const Skeleton& s, Side side) {
  // Between the middle and ring MCPs: the middle of the knuckle line.
  return 0.5 * (s.joint(finger_joint(side, 2, 0)).offset_mm + s.joint(finger_joint(side, 3, 0)).offset_mm);
}
}  // namespace

Scene::Scene(const Skeleton& skeleton, const Fretboard& board, const GuitarPlacement& g, const HandPlacement& hands)
    : skeleton_(&skeleton), board_(&board), hands_(hands) {
  const double e = deg(g.neck_elevation_deg), a = deg(g.neck_yaw_deg), tilt = deg(g.board_tilt_deg);
  const glm::dvec3 toward_nut(std::cos(e) * std::cos(a), std::sin(e), std::cos(e) * std::sin(a));
  const glm::dvec3 y = -toward_nut;                                             // fretboard y: toward the body
  glm::dvec3 x = glm::dvec3(0, -1, 0) - glm::dot(glm::dvec3(0, -1, 0), y) * y;  // toward string 1: the floor side
  x = glm::normalize(x);
  glm::dvec3 z = glm::cross(y, x);  // out of the board, toward the audience (x * y = -z: left-handed)
  // Turn the board up toward the player's eyes: rotate x and z together about y.
  const glm::dvec3 xt = std::cos(tilt) * x + std::sin(tilt) * z;
  const glm::dvec3 zt = std::cos(tilt) * z - std::sin(tilt) * x;
  world_from_fretboard_.linear = glm::dmat3(xt, y, zt);
  const glm::dvec3 twelfth = skeleton.shoulder_world(Side::kLeft).mm + g.twelfth_fret_from_left_shoulder_mm;
  world_from_fretboard_.translation_mm = twelfth - y * board.fret_y_mm(12);
  fretboard_from_world_ = world_from_fretboard_.inverse();
}

double Scene::fret_y_mm(double fret) const {
  const auto& spec = board_->spec();
  return spec.scale_length_mm * (1.0 - std::pow(2.0, -(fret + spec.capo) / 12.0));
}

double Scene::string_height_mm(double y_mm) const {
  // Action: 0.8 mm over the nut, 3.5 mm at the 12th fret (half the scale), straight in between.
  return 0.8 + 2.7 * y_mm / (0.5 * board_->spec().scale_length_mm);
}

double Scene::knuckle_y_mm(double hand_fret) const {
  const double lo = std::max(hand_fret, 1.0);
  auto press_y = [&](double f) { return fret_y_mm(f) - 0.25 * (fret_y_mm(f) - fret_y_mm(f - 1.0)); };
  return 0.5 * (press_y(lo) + press_y(lo + 3.0));
}

HandFrame Scene::fretting_hand(double hand_fret, double blend) const {
  const glm::dmat3& m = world_from_fretboard_.linear;
  const glm::dvec3 xw = m[0], yw = m[1], zw = m[2];
  // The knuckle line's middle over the middle of the four frets under the fingers.
  const double yc = knuckle_y_mm(hand_fret);
  const WorldPoint k =
      to_world(FretboardPoint(board_->string_x_mm(1, yc) + hands_.knuckle_outside_mm, yc, hands_.knuckle_height_mm));
  const glm::dvec3 ref = knuckle_reference(*skeleton_, Side::kLeft);
  const JointDef& wrist = skeleton_->joint(joint_index(Side::kLeft, kWrist));
  const double flex = deg(hands_.high_strings_deg + (hands_.low_strings_deg - hands_.high_strings_deg) * blend);
  // The knuckle line parallel to the neck (radial toward the nut); the hand's distal axis is the
  // one nearest the forearm's line (a straight wrist), found from a first arm solve.
  const glm::dvec3 r = -yw;
  auto frame = [&](glm::dvec3 distal) {
    distal = glm::normalize(distal - glm::dot(distal, r) * r);
    const glm::dvec3 p = glm::cross(distal, r);  // left hand: palmar = distal x radial
    return glm::dmat3(distal, r, p) * glm::transpose(rest_axes(Side::kLeft)) * axis_angle(wrist.dof[1].axis, flex);
  };
  const double b = deg(hands_.palm_tilt_deg);
  HandFrame h;
  h.rotation = frame(-xw * std::cos(b) + zw * std::sin(b));
  h.wrist = WorldPoint(k.mm - h.rotation * ref);
  Pose pose;
  solve_arm(*skeleton_, Side::kLeft, h.rotation, h.wrist, elbow_hint(Side::kLeft), pose);
  const auto js = static_cast<std::size_t>(joint_index(Side::kLeft, kShoulder));
  const glm::dvec3 elbow = skeleton_->shoulder_world(Side::kLeft).mm +
                           skeleton_->local_rotation(joint_index(Side::kLeft, kShoulder), pose.q[js]) *
                               skeleton_->joint(joint_index(Side::kLeft, kElbow)).offset_mm;
  h.rotation = frame(k.mm - elbow);
  h.wrist = WorldPoint(k.mm - h.rotation * ref);
  return h;
}

HandFrame Scene::plucking_hand() const {
  const glm::dmat3& m = world_from_fretboard_.linear;
  const glm::dvec3 xw = m[0], yw = m[1], zw = m[2];
  const glm::dvec3 p = -zw;  // the palm faces the strings
  const WorldPoint k =
      to_world(FretboardPoint(hands_.pluck_knuckle_x_mm, pluck_y_mm() - 5.0, hands_.pluck_knuckle_height_mm));
  const glm::dvec3 ref = knuckle_reference(*skeleton_, Side::kRight);
  auto frame = [&](glm::dvec3 distal) {
    distal = glm::normalize(distal - glm::dot(distal, p) * p);
    const glm::dvec3 r = glm::cross(distal, p);  // right hand: radial = distal x palmar
    return glm::dmat3(distal, r, p) * glm::transpose(rest_axes(Side::kRight));
  };
  HandFrame h;
  h.rotation = frame(xw + 0.25 * yw);  // toward string 1, a little toward the bridge
  h.wrist = WorldPoint(k.mm - h.rotation * ref);
  // Then the distal axis nearest the forearm's line (a straight wrist), from a first arm solve.
  Pose pose;
  solve_arm(*skeleton_, Side::kRight, h.rotation, h.wrist, elbow_hint(Side::kRight), pose);
  const auto js = static_cast<std::size_t>(joint_index(Side::kRight, kShoulder));
  const glm::dvec3 elbow = skeleton_->shoulder_world(Side::kRight).mm +
                           skeleton_->local_rotation(joint_index(Side::kRight, kShoulder), pose.q[js]) *
                               skeleton_->joint(joint_index(Side::kRight, kElbow)).offset_mm;
  h.rotation = frame(k.mm - elbow);
  h.wrist = WorldPoint(k.mm - h.rotation * ref);
  return h;
}

glm::dvec3 Scene::elbow_hint(Side side) const {
  // The fretting elbow hangs down and a little out; the plucking forearm lies over the lower bout.
  return side == Side::kLeft ? glm::normalize(glm::dvec3(0.35, -1.0, -0.15))
                             : glm::normalize(glm::dvec3(-0.7, -0.6, -0.25));
}

}  // namespace gtr::ik
