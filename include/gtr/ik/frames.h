// Coordinate frames as types, so that a point in one frame cannot be used where another frame is
// expected: the "Animating Guitar" design failed exactly at the world -> local conversion.
//
// All lengths are millimetres, all angles radians.
//
// Frames used by the ik stage:
//  - World (right-handed, mm): origin on the floor below the middle of the player's seat; +x to the
//    player's left, +y up, +z forward (the way the player faces, toward the audience).
//  - Fretboard (mm), exactly as gtr/core/guitar.h defines it: origin at the nut on the neck's centre
//    line, x across the strings toward string 1, y along the neck toward the body, z out of the
//    board. NOTE: for a right-handed player this frame is LEFT-handed in the world (string 1 is
//    nearest the floor, the body is to the player's right, the board faces the audience: x * y = -z).
//    The world<-fretboard map therefore is an isometry with determinant -1; never take a cross
//    product of fretboard vectors and expect the world's orientation — cross products are done in
//    the world frame only.
//  - JointLocal (mm): the rest-aligned frame of one skeleton joint (origin at the joint, axes those
//    of the world at the rest pose, rotated with the joint). Which joint is a runtime index.
#pragma once

#include <glm/glm.hpp>

namespace gtr::ik {

struct WorldFrame {};
struct FretboardFrame {};
struct JointLocalFrame {};

// A position in frame F (millimetres).
template <class F>
struct Point {
  glm::dvec3 mm{0.0};
  Point() = default;
  explicit Point(const glm::dvec3& v) : mm(v) {}
  Point(double x, double y, double z) : mm(x, y, z) {}
};

// A free vector in frame F (a displacement in mm, or a unit direction): not moved by translations.
template <class F>
struct Vector {
  glm::dvec3 v{0.0};
  Vector() = default;
  explicit Vector(const glm::dvec3& w) : v(w) {}
  Vector(double x, double y, double z) : v(x, y, z) {}
};

template <class F>
Vector<F> operator-(const Point<F>& a, const Point<F>& b) {
  return Vector<F>(a.mm - b.mm);
}
template <class F>
Point<F> operator+(const Point<F>& a, const Vector<F>& d) {
  return Point<F>(a.mm + d.v);
}
template <class F>
double distance_mm(const Point<F>& a, const Point<F>& b) {
  return glm::length(a.mm - b.mm);
}

// An isometry To <- From: p_to = linear * p_from + translation_mm. `linear` is orthonormal; its
// determinant is +1 between right-handed frames and -1 between the world and the fretboard.
template <class To, class From>
struct Transform {
  glm::dmat3 linear{1.0};
  glm::dvec3 translation_mm{0.0};

  Point<To> operator()(const Point<From>& p) const { return Point<To>(linear * p.mm + translation_mm); }
  Vector<To> operator()(const Vector<From>& d) const { return Vector<To>(linear * d.v); }
  Transform<From, To> inverse() const {
    Transform<From, To> inv;
    inv.linear = glm::transpose(linear);  // orthonormal
    inv.translation_mm = -(inv.linear * translation_mm);
    return inv;
  }
};

// Composition: (A <- B) * (B <- C) = (A <- C). A frame mismatch does not compile.
template <class A, class B, class C>
Transform<A, C> operator*(const Transform<A, B>& ab, const Transform<B, C>& bc) {
  Transform<A, C> ac;
  ac.linear = ab.linear * bc.linear;
  ac.translation_mm = ab.linear * bc.translation_mm + ab.translation_mm;
  return ac;
}

using WorldPoint = Point<WorldFrame>;
using FretboardPoint = Point<FretboardFrame>;
using LocalPoint = Point<JointLocalFrame>;
using WorldVector = Vector<WorldFrame>;
using FretboardVector = Vector<FretboardFrame>;
using WorldFromFretboard = Transform<WorldFrame, FretboardFrame>;
using WorldFromLocal = Transform<WorldFrame, JointLocalFrame>;

}  // namespace gtr::ik
