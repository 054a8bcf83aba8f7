// One arm and its hand posed by FABRIK: the shoulder-elbow-wrist chain reaches the wrist target,
// five constrained finger chains reach their fingertip targets, and the palm is the sub-base that
// joins them (Aristidou & Lasenby's several end effectors: each finger's forward pass proposes a
// palm position, the palm goes to the centroid of the proposals, the arm follows).
//
// Fingers first: the arm is solved to the desired wrist frame, the fingers reach from there, and the
// palm moves only when a pressing finger cannot reach from where it is. Every position this job
// reports is forward kinematics of the joint angles it writes, so what the renderer draws, what the
// BVH holds and what contact() measures are one and the same pose.
//
// Finger constraints (see FingerChainConstraint in arm_ik.cpp): the finger stays in the plane its
// MCP abduction defines (the PIP and DIP hinge axes), the MCP swing lies in an elliptic cone
// (flexion 0..90 deg by abduction +-20 deg, Aristidou & Lasenby's quadrant ellipses), PIP is clamped
// to 0..100 deg, and DIP = 2/3 PIP exactly.
//
// Two finger solvers (FingerSolver): the paper's FABRIK with those constraints applied inside every
// pass, and a closed form (the default). Why the closed form: a long finger has exactly three free
// angles once DIP = 2/3 PIP (abduction, MCP flexion, PIP) for a three-dimensional target, and all its
// flexion axes are parallel, so the abduction picks the plane through the target, the PIP follows
// from the MCP-tip distance (monotone in the PIP over its range: one safeguarded Newton solve) and
// the MCP flexion from the angle. It is exact wherever the target is reachable, a continuous
// function of the target where it is not (the nearest pose within the limits), which keeps joint
// speeds bounded between frames, and an order of magnitude cheaper than iterating. The thumb
// (CMC 2, MCP, IP, all flexions parallel too) is the same with one redundant angle, resolved by
// trying a few IP/MCP ratios. FABRIK stays the solver of the arm chain and of the palm as the
// sub-base of several end effectors, and can be selected for the fingers.
//
// All positions are world frame, millimetres. Thread safety: a job only touches its own inputs and
// the caller-owned pose/result; no allocation.
#pragma once

#include <array>
#include <cstddef>
#include <glm/glm.hpp>
#include <memory>

#include "gtr/ik/frames.h"
#include "gtr/ik/skeleton.h"

namespace gtr::ik {

enum class FingerGoal {
  kRelaxed,  // no target: flexed a third of its range
  kHover,    // reach the target if it can, never moves the palm
  kPress,    // reach the target; may pull the palm (and so the arm) when it cannot
};

struct FingerTarget {
  FingerGoal goal = FingerGoal::kRelaxed;
  WorldPoint tip_world;  // the fingertip pad centre's goal (world, mm)
  bool flat = false;     // barre: PIP (and so DIP) held within a few degrees of straight
  // flat only: the direction (world, unit) the straight finger should lie along, from its base toward
  // its tip (a barre: along the fret wire, across the strings). Zero = any direction. The palm's
  // sub-base steps then put the base where the straight finger lies on that line through the tip.
  glm::dvec3 line_dir_world{0.0};
  double weight = 1.0;  // kPress: its share in the palm's centroid (0..1; ramps keep the palm smooth)
  // The finger's plane (its MCP abduction). By default the plane through the target, which is exact
  // wherever the target is reachable; but near the abduction axis (a curled fingertip under its
  // knuckle, at distance rho from the axis) that plane turns at v / rho for a target moving at v, and
  // flips when the target passes beside the knuckle: a fingertip crossing there would swing the
  // abduction faster than any finger turns. `fixed_plane` solves the finger in the plane at
  // `plane_abduction_rad` (clamped to the range) instead, nearest to the target within it: the
  // motion plans that angle smoothly between the presses, where exactness matters.
  bool fixed_plane = false;
  double plane_abduction_rad = 0.0;
};

struct FingerSolve {
  WorldPoint tip_world;              // where the fingertip really is (forward kinematics)
  double distance_mm = 0.0;          // to its target (0 for relaxed fingers)
  double line_miss_mm = 0.0;         // a flat finger with a line: its base from where the line wants it (else 0)
  double plane_abduction_rad = 0.0;  // abduction of the plane it was solved in (before the elliptic cone)
  int iterations = 0;                // FABRIK iterations of the last finger solve
  bool reached = false;              // distance_mm <= reach_tolerance_mm
};

struct ArmSolve {
  std::array<FingerSolve, kFingers> fingers{};
  WorldPoint wrist_world;         // where the wrist really is
  WorldPoint wrist_target_world;  // the wrist target of the final arm solve (after the sub-base steps)
  double palm_shift_mm = 0.0;     // |wrist_target_world - job's wrist_world|: how far the sub-base moved it
  double wrist_error_mm = 0.0;    // |wrist_world - wrist_target_world|: the arm's joint limits
  int palm_iterations = 0;        // sub-base (centroid) iterations run
};

enum class FingerSolver {
  kClosedForm,  // exact where reachable, continuous where not (see above); the default
  kFabrik,      // Aristidou & Lasenby's FABRIK with the finger constraints inside each pass
};

// Solves remembered for Motions made again of the same notes (rehearsal plays a passage's onsets
// again and again; a take and its alternative share their warm-up and most of their hands): arm
// solves (ArmIkJob::Run) and the palm planner's fretting placements with their palm-turn search
// (most of a Motion's cost on barres and stretches). A solve is looked up by the bits of all of its
// inputs, so what comes out is the same with or without a memo. Only for the solves of one body
// (the skeleton is not in the key: its owner makes one for one body, board, placement and options,
// as perform::PerformanceStream does). Bounded (each kind is emptied when full); thread-safe.
class SolveMemo {
 public:
  explicit SolveMemo(std::size_t capacity = 4096);
  ~SolveMemo();
  SolveMemo(const SolveMemo&) = delete;
  SolveMemo& operator=(const SolveMemo&) = delete;
  std::size_t hits() const;    // both kinds
  std::size_t misses() const;  // both kinds

  struct Impl;  // src/ik/solve_memo.h
  Impl& impl() { return *impl_; }

 private:
  std::unique_ptr<Impl> impl_;
};

struct ArmIkJob {
  const Skeleton* skeleton = nullptr;  // required
  Side side = Side::kLeft;
  // Desired wrist joint frame: rotation world <- wrist local, and the wrist position (world, mm).
  glm::dmat3 hand_rotation_world{1.0};
  WorldPoint wrist_world;
  // Where the elbow should hang (world direction from the shoulder); picks the arm's swivel.
  glm::dvec3 elbow_hint_world{0, -1, 0};
  std::array<FingerTarget, kFingers> fingers{};
  FingerSolver solver = FingerSolver::kClosedForm;
  double tolerance_mm = 0.01;       // FABRIK tolerance for each finger chain (kFabrik)
  double reach_tolerance_mm = 0.5;  // a pressing finger closer than this has reached
  int finger_iterations = 32;       // FABRIK cap per finger solve (kFabrik)
  // Cap on sub-base iterations: while a pressing finger (weight > 0) misses, the wrist moves to the
  // weighted centroid of every pressing finger's proposal (its base moved by its miss), the arm
  // follows and the fingers reach again. 0 = the wrist stays where asked.
  int palm_iterations = 12;
  Pose* pose = nullptr;        // required: this arm's joints are overwritten
  ArmSolve* result = nullptr;  // required
  SolveMemo* memo = nullptr;   // optional: Run looks its solve up there first

  bool Validate() const;
  bool Run() const;

 private:
  bool solve() const;  // Run without the memo
};

// Forward kinematics of one arm's shoulder-elbow-wrist chain in `pose`: the wrist joint's world
// rotation and position (the palm frame the fingers are solved from).
void wrist_frame(const Skeleton& skeleton, Side side, const Pose& pose, glm::dmat3& rotation_world,
                 glm::dvec3& wrist_world);

// The plane of a long finger (1..4) toward `target_world`, seen from the palm frame (wrist rotation
// and position): the MCP abduction (rad) whose plane holds the target, as ArmIkJob's default where
// that is within the range; beyond it a continuous function of the target (from one limit to the
// other around the rest of the half turn) where the job's default clamps to the nearer limit and so
// jumps where the target passes straight beside the knuckle. `behind_mm` > 0 measures the plane from a point that far
// proximal of the knuckle along the palm instead: not exact, but well conditioned however near the knuckle the target
// passes (the plane turns at most at v / behind_mm for a target moving at v).
double finger_plane_rad(const Skeleton& skeleton, Side side, int finger, const glm::dmat3& wrist_rotation_world,
                        const glm::dvec3& wrist_world, const glm::dvec3& target_world, double behind_mm = 0.0);

// The shoulder-elbow-wrist chain alone: FABRIK to the wrist position, then the joint angles by
// explicit world -> local conversion (shoulder 3, elbow 1, wrist 3 to meet the hand rotation),
// clamped to their ranges. Writes the shoulder, elbow and wrist angles of `side` into `pose`.
// Returns the wrist position that forward kinematics gives for the clamped angles.
WorldPoint solve_arm(const Skeleton& skeleton, Side side, const glm::dmat3& hand_rotation_world,
                     const WorldPoint& wrist_world, const glm::dvec3& elbow_hint_world, Pose& pose);

}  // namespace gtr::ik
