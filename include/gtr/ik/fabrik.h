// FABRIK: Forward And Backward Reaching Inverse Kinematics (Aristidou & Lasenby, "FABRIK: A fast,
// iterative solver for the Inverse Kinematics problem", Graphical Models 73(5), 2011), Algorithm 1,
// as a job in the ozz-animation style: fill the inputs, Validate(), Run(); the outputs live in
// caller-owned memory and nothing is allocated.
//
// One chain p_0..p_{n-1} with fixed base p_0 and bone lengths d_i = |p_{i+1} - p_i|:
//  - unreachable target (|t - p_0| > sum d_i): the chain is stretched straight toward it;
//  - reachable: alternate a forward pass (p_{n-1} := t, then back to the base) and a backward pass
//    (p_0 := base, then out to the tip) until |p_{n-1} - t| <= tolerance or the iteration cap;
//  - the straight-chain singularity (a straight chain whose line passes through a reachable
//    target never bends) is broken by bending the first bone slightly toward `bend_hint_mm`.
// Joint constraints plug in through FabrikConstraint, applied inside each pass, joint by joint.
// Several end effectors (sub-bases, centroid of the chains' proposals) are built on this in
// arm_ik.h, where the palm is the sub-base of the five fingers.
//
// Any frame works as long as all inputs share it; the arm and hand solvers use the world frame (mm).
// Thread safety: a job touches only its own inputs and outputs.
#pragma once

#include <glm/glm.hpp>
#include <span>

namespace gtr::ik {

// Joint constraints applied inside the passes. Each hook may move only the joint it is given, and
// must keep the bone length to its already-placed neighbour (rotate about that neighbour).
class FabrikConstraint {
 public:
  virtual ~FabrikConstraint() = default;
  // Before each iteration (and before the unreachable stretch), with the target.
  virtual void begin_iteration(std::span<glm::dvec3> /*joints*/, const glm::dvec3& /*target*/) {}
  // Forward pass: joints[i] was just placed from joints[i+1] (i = n-2 .. 0).
  virtual void forward(std::span<glm::dvec3> /*joints*/, int /*i*/) {}
  // Backward pass: joints[i+1] was just placed from joints[i] (i = 0 .. n-2).
  virtual void backward(std::span<glm::dvec3> /*joints*/, int /*i*/) {}
};

struct FabrikResult {
  int iterations = 0;        // forward+backward pairs run (0 for the unreachable stretch)
  double distance_mm = 0.0;  // |p_{n-1} - target| at the end
  bool reachable = false;    // |target - base| <= total length
  bool converged = false;    // distance_mm <= tolerance
};

struct FabrikChainJob {
  // In: the starting configuration; out: the solved one. joints_mm[0] is the fixed base. >= 2 joints.
  std::span<glm::dvec3> joints_mm;
  // Bone lengths, size joints_mm.size() - 1, each > 0 (mm).
  std::span<const double> lengths_mm;
  glm::dvec3 target_mm{0.0};
  double tolerance_mm = 1e-3;  // > 0
  int max_iterations = 64;     // >= 1
  // Direction to bend a straight chain toward (any frame vector; need not be unit). Zero = any.
  glm::dvec3 bend_hint_mm{0.0};
  FabrikConstraint* constraint = nullptr;  // optional
  FabrikResult* result = nullptr;          // required

  bool Validate() const;
  // Returns false (and touches nothing) when Validate() fails.
  bool Run() const;
};

// Cyclic Coordinate Descent on the same chain and in the same harness (the baseline the FABRIK
// paper compares against): one iteration is a sweep from the joint before the tip down to the base,
// each joint rotating the rest of the chain so that the tip points at the target. Unconstrained.
struct CcdChainJob {
  std::span<glm::dvec3> joints_mm;
  glm::dvec3 target_mm{0.0};
  double tolerance_mm = 1e-3;
  int max_iterations = 1000;
  FabrikResult* result = nullptr;  // same fields as FABRIK's

  bool Validate() const;
  bool Run() const;
};

}  // namespace gtr::ik
