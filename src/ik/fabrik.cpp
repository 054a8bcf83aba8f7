#include "gtr/ik/fabrik.h"

#include <cmath>
#ifdef GTR_IK_TRACE
#include <cstdio>
#endif

#include "gtr/ik/skeleton.h"

namespace gtr::ik {

namespace {

bool finite(const glm::dvec3& v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }

// A unit vector perpendicular to `v` (v != 0), deterministic.
glm::dvec3 any_perpendicular(const glm::dvec3& v) {
  const glm::dvec3 a = std::abs(v.x) < 0.9 * glm::length(v) ? glm::dvec3(1, 0, 0) : glm::dvec3(0, 1, 0);
  return glm::normalize(glm::cross(v, a));
}

// Places `moving` on the sphere of radius d around `fixed`, along the line toward its old position
// (the paper's p' = (1 - lambda) fixed + lambda moving, lambda = d / r). A coincident point keeps
// the direction `fallback`.
void reach(const glm::dvec3& fixed, glm::dvec3& moving, double d, const glm::dvec3& fallback) {
  const glm::dvec3 delta = moving - fixed;
  const double r = glm::length(delta);
  moving = r > 1e-12 ? fixed + delta * (d / r) : fixed + fallback * d;
}

}  // namespace

bool FabrikChainJob::Validate() const {
  if (joints_mm.size() < 2 || lengths_mm.size() + 1 != joints_mm.size() || result == nullptr) return false;
  if (!(tolerance_mm > 0.0) || max_iterations < 1 || !finite(target_mm)) return false;
  for (double d : lengths_mm)
    if (!(d > 0.0) || !std::isfinite(d)) return false;
  for (const auto& p : joints_mm)
    if (!finite(p)) return false;
  return true;
}

bool FabrikChainJob::Run() const {
  if (!Validate()) return false;
  const int n = static_cast<int>(joints_mm.size());
  auto P = [&](int i) -> glm::dvec3& { return joints_mm[static_cast<std::size_t>(i)]; };
  auto D = [&](int i) { return lengths_mm[static_cast<std::size_t>(i)]; };
  FabrikResult& out = *result;
  out = {};

  double total = 0.0;
  for (double d : lengths_mm) total += d;
  const glm::dvec3 base = P(0);
  const glm::dvec3 to_target = target_mm - base;
  const double dist = glm::length(to_target);
  const glm::dvec3 toward = dist > 1e-12 ? to_target / dist : glm::dvec3(0, 0, 1);
  out.reachable = dist <= total;

  if (constraint) constraint->begin_iteration(joints_mm, target_mm);
  if (!out.reachable) {
    // Stretch toward the target: p_{i+1} = (1 - lambda_i) p_i + lambda_i t, lambda_i = d_i / |t - p_i|.
    for (int i = 0; i + 1 < n; ++i) {
      const double r = glm::length(target_mm - P(i));
      const double lambda = D(i) / r;
      P(i + 1) = (1.0 - lambda) * P(i) + lambda * target_mm;
      if (constraint) constraint->backward(joints_mm, i);
    }
    out.distance_mm = glm::length(P(n - 1) - target_mm);
    out.converged = out.distance_mm <= tolerance_mm;
    return true;
  }

  // The straight-chain singularity: every bone along the base->target line.
  bool straight = dist > 1e-9;
  for (int i = 0; straight && i + 1 < n; ++i) {
    const glm::dvec3 b = P(i + 1) - P(i);
    straight = glm::length(glm::cross(b, toward)) < 1e-9 * D(i);
  }
  if (straight) {
    glm::dvec3 side = bend_hint_mm - glm::dot(bend_hint_mm, toward) * toward;
    side = glm::length(side) > 1e-12 ? glm::normalize(side) : any_perpendicular(toward);
    const glm::dvec3 first = glm::normalize(P(1) - P(0));
    const glm::dvec3 bent = glm::normalize(first * std::cos(0.05) + side * std::sin(0.05));
    const glm::dvec3 shift = P(0) + bent * D(0) - P(1);
    for (int i = 1; i < n; ++i) P(i) += shift;
  }

  double dif = glm::length(P(n - 1) - target_mm);
  while (dif > tolerance_mm && out.iterations < max_iterations) {
    if (constraint && out.iterations > 0) constraint->begin_iteration(joints_mm, target_mm);
    // Stage 1: forward reaching, from the end effector to the base.
    P(n - 1) = target_mm;
    for (int i = n - 2; i >= 0; --i) {
      reach(P(i + 1), P(i), D(i), -toward);
      if (constraint) constraint->forward(joints_mm, i);
    }
    // Stage 2: backward reaching, from the base back out.
    P(0) = base;
    for (int i = 0; i + 1 < n; ++i) {
      reach(P(i), P(i + 1), D(i), toward);
      if (constraint) constraint->backward(joints_mm, i);
    }
    ++out.iterations;
    dif = glm::length(P(n - 1) - target_mm);
#ifdef GTR_IK_TRACE
    std::fprintf(stderr, "it %d dif %g\n", out.iterations, dif);
#endif
  }
  out.distance_mm = dif;
  out.converged = dif <= tolerance_mm;
  return true;
}

bool CcdChainJob::Validate() const {
  if (joints_mm.size() < 2 || result == nullptr || !(tolerance_mm > 0.0) || max_iterations < 1 || !finite(target_mm))
    return false;
  for (const auto& p : joints_mm)
    if (!finite(p)) return false;
  return true;
}

bool CcdChainJob::Run() const {
  if (!Validate()) return false;
  const int n = static_cast<int>(joints_mm.size());
  auto P = [&](int i) -> glm::dvec3& { return joints_mm[static_cast<std::size_t>(i)]; };
  FabrikResult& out = *result;
  out = {};
  double total = 0.0;
  for (int i = 0; i + 1 < n; ++i) total += glm::length(P(i + 1) - P(i));
  out.reachable = glm::length(target_mm - P(0)) <= total;
  double dif = glm::length(P(n - 1) - target_mm);
  while (dif > tolerance_mm && out.iterations < max_iterations) {
    for (int i = n - 2; i >= 0; --i) {
      const glm::dvec3 a = P(n - 1) - P(i), b = target_mm - P(i);
      const glm::dvec3 axis = glm::cross(a, b);
      const double s = glm::length(axis);
      if (s < 1e-15) continue;
      const double angle = std::atan2(s, glm::dot(a, b));
      const glm::dmat3 r = axis_angle(axis / s, angle);
      for (int k = i + 1; k < n; ++k) P(k) = P(i) + r * (P(k) - P(i));
    }
    ++out.iterations;
    dif = glm::length(P(n - 1) - target_mm);
  }
  out.distance_mm = dif;
  out.converged = dif <= tolerance_mm;
  return true;
}

}  // namespace gtr::ik
