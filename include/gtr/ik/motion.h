// Motion over time: both arms and hands of the seated player, from a Score and its fingering Plan.
//
// Built once (it schedules hand shifts, finger presses and plucking strokes), then queried:
// `pose(t)` for any t solves both arms with FABRIK (arm_ik.h) for the targets at t, with constant
// memory per query (nothing is allocated; the same t always gives the same pose). The schedule:
//  - Hand shifts follow a minimum-jerk path, timed to arrive `press_s + press_lead_s` before the
//    next event but never faster than the limits (`limits`, HandLimits) allow; if there is not
//    enough time the hand leaves right after the previous onset and arrives late, and the fingers
//    press late — the pose shows where they really are.
//  - A fretting finger hovers over its next target (anticipation), presses in `press_s` (minimum
//    jerk) so that it is down `press_lead_s` before the onset, holds until the note ends (or until
//    the finger or the hand is needed elsewhere, or the palm moves on under it for a later note:
//    lift_held_off_palm_moves), and lifts in `lift_s`. Idle fingers hover over their home fret (one
//    finger per fret from the hand position), and where that is out of their reach stay
//    kIdleClearanceMm above the strings rather than lying on them (keep_idle_fingers_clear).
//  - The palm (both hands): where the fingers cannot reach a note's targets from the hand's planned
//    frame, the wrist is moved — planned once per note event, not per query. At each onset the
//    static arm solve (arm_ik.h, the palm as FABRIK's sub-base) finds the wrist offset from which
//    every finger pressing a new note reaches it; fingers still holding an earlier note count with
//    `held_weight` and give way (lift) when both cannot be had. The offset then follows a
//    minimum-jerk path between events (bounded by `limits.palm_speed_mm_s` / `palm_accel_mm_s2`), arriving
//    `press_lead_s` before the onset, so pose(t) never jumps and joints stay within human speed.
//  - Notes pressed within `palm_group_s` of an onset in the same position (a grace note, a rolled
//    chord, a fast arpeggio): the hand and the palm are placed for all of them at the first, since
//    no move fits between (before, the palm's correction for the second came up to ~100 ms late).
//    The plucking palm likewise, for strokes of different fingers that close (a bass and the next
//    string 4 ms later: the index never reached its string).
//  - Joint speed off the string: where solving a fretting finger for its fingertip target would turn
//    a joint faster than the finger can (a fingertip stretched toward a point at the edge of its
//    reach, a transit whose joints turn far, a lift from a held note dragged out of reach), the
//    finger moves on a minimum-jerk path in joint space between the solve's own poses instead,
//    planned once (plan_joint_moves): the presses stay where and when the schedule puts them.
//  - Collisions: fingertips (radius `fingertip_radius_mm`) on neighbouring strings may not overlap;
//    the finger on the lower-pitched string (higher string number) gives way toward the nut,
//    staying inside its fret. A barre (plan's `barre`) lays the index flat across its strings.
//  - Plucking: the thumb takes the strings the plan gives it, i m a the others (if the plan gives
//    one treble finger two strings of a chord, they are spread over i m a from the lowest string);
//    each pluck is a minimum-jerk stroke across the string whose midpoint crosses it exactly at the
//    onset. One finger given several strings of one chord sweeps them in order (a strum).
//
// `contact(t)` and `crossings(t0, t1)` measure the posed fingertips, not the plan: the perform stage
// decides from them what sounds. Times in seconds, lengths in mm, fretboard frame of guitar.h.
// Thread safety: const queries may run concurrently from several threads.
#pragma once

#include <array>
#include <memory>
#include <vector>

#include "gtr/core/guitar.h"
#include "gtr/core/hand_limits.h"
#include "gtr/core/score.h"
#include "gtr/fingering/plan.h"
#include "gtr/ik/arm_ik.h"
#include "gtr/ik/scene.h"
#include "gtr/ik/skeleton.h"

namespace gtr::ik {

struct MotionOptions {
  double press_s = 0.030;               // hover -> pressed
  double press_lead_s = 0.010;          // pressed this long before the onset
  double lift_s = 0.025;                // pressed -> hover after the note
  double press_during_shift_s = 0.030;  // a press may begin this long before its hand shift ends (the
                                        // fingertip reaches over the shift's last few mm)
  double hover_mm = 8.0;                // fingertip pad above its string while hovering
  double fingertip_radius_mm = 6.0;     // pad radius: the chain's tip is the pad centre
  double fret_height_mm = 1.2;          // a pressed string touches the fret wire at this height
  double press_tolerance_mm = 0.6;      // pad within this of the wire height counts as pressing
  // How fast the hand shifts, a fingertip travels between hover points and the palm moves (the
  // same limits the fingering's optimiser and the live hands hold).
  HandLimits limits;
  double stroke_s = 0.040;            // one pluck stroke; it crosses the string at its midpoint
  double stroke_half_width_mm = 6.0;  // stroke starts/ends this far either side of the string
  double approach_s = 0.120;          // plucking finger: rest -> stroke start, stroke end -> rest
  double strum_spread_s = 0.008;      // one finger sweeping several strings: about this apart
  double held_weight = 0.25;          // a finger holding an earlier note, in the palm's centroid (new = 1)
  double barre_weight = 50.0;  // a new barre in the palm's centroid: it holds several strings, so the others give way
  double palm_move_max_s = 0.250;  // a palm correction takes the time there is since the last onset, up to this
  // Notes pressed this soon after an onset (a grace note, a rolled chord, a fast arpeggio) are
  // placed for with that onset's: no palm move of at least min_palm_move_s fits between them.
  double palm_group_s = 0.060;
  int palm_plan_iterations = 40;    // sub-base iterations of the per-event static solve
  double palm_turn_max_deg = 24.0;  // the planned palm may also turn this much when fingers cannot reach
  FingerSolver finger_solver = FingerSolver::kClosedForm;
  // A fretting finger's plane off the string (see PlanePlan, motion_schedule.h): measured from this far behind
  // its knuckle (a fingertip sweeping past its knuckle at ~1 m/s would otherwise turn the abduction
  // faster than a finger can), and blended into the exact plane of a press over this long.
  double plane_behind_mm = 60.0;
  double plane_blend_s = 0.100;
  // A note repeated by the same finger at the same fret of the same string, as the string's very
  // next note, with the onsets closer than a lift and a press again take, is played with the finger
  // held down (one press through both: the pluck sounds the string again).
  bool hold_repeated_notes = true;
  // Not an option: a memo of solves shared by the Motions made with these options (null: none).
  // See SolveMemo (arm_ik.h).
  std::shared_ptr<SolveMemo> solve_memo;
};

enum class PressState { kNone, kTouching, kPressing };

// What the fretting hand does to one string at time t.
struct StringContact {
  int finger = 0;  // 1 index .. 4 little; 0 = no finger on this string
  int fret = 0;    // the fret space the fingertip is in (counted from the capo)
  PressState state = PressState::kNone;
  double target_distance_mm = -1.0;  // fingertip to its planned target on this string; -1 if none
};

struct Contact {
  double time_s = 0.0;
  std::array<StringContact, kStrings> strings{};  // index 0 = string 1
};

// A plucking finger crossing a string.
struct Crossing {
  int string = 0;         // 1..6
  char finger = 'i';      // p i m a
  double time_s = 0.0;    // when the fingertip crossed the string's line
  double depth_mm = 0.0;  // how far below the string's height the pad centre passed (>= 0 = touched it)
};

struct Crossings {
  static constexpr int kMax = 32;  // per query; query shorter windows for dense music
  std::array<Crossing, kMax> items{};
  int count = 0;
};

struct MotionFrame {
  double time_s = 0.0;
  Pose pose;
  PoseState state;                  // forward kinematics of `pose` (world frame)
  std::array<ArmSolve, 2> solve{};  // [Side]: per finger where it is and how far from its target
  std::array<std::array<FingerTarget, kFingers>, 2> targets{};  // what each finger aimed at
};

// The schedule the planners make (hand shifts, presses, strokes, palm, planes, joint moves): plain
// data, private to the stage (src/ik/motion_schedule.h).
struct MotionSchedule;
struct Press;
struct PlanePlan;

class Motion {
 public:
  Motion(const Score& score, const fingering::Plan& plan, const Fretboard& board, const Anthropometry& body = {},
         const MotionOptions& options = {}, const GuitarPlacement& guitar = {}, const HandPlacement& hands = {});
  ~Motion();
  Motion(const Motion&) = delete;  // holds a Scene that points into itself
  Motion& operator=(const Motion&) = delete;

  const Skeleton& skeleton() const { return skeleton_; }
  const Scene& scene() const { return scene_; }
  const MotionOptions& options() const { return options_; }
  double duration_s() const { return duration_s_; }

  void pose(double t, MotionFrame& out) const;
  MotionFrame pose(double t) const {
    MotionFrame f;
    pose(t, f);
    return f;
  }
  // Takes over from another motion's pose (a seam between two windows of perform::PerformanceStream,
  // each planned from its own notes): from `seam_s` the pose is this motion's own plus what `from`
  // differs from it at the seam, joint angle by joint angle, fading to nothing on a minimum-jerk ramp
  // (a lead-in) timed so the fade turns no joint faster than kLeadInSpeedShare of its speed limit
  // (at least kMinLeadInS, at most kMaxLeadInS): pose(seam_s) is `from`, and no joint jumps. The
  // contact and the crossings measure the pose with its lead-in, so what sounds is what is posed.
  // Call before any query (not concurrently with one); a second call replaces the first.
  static constexpr double kLeadInSpeedShare = 0.5, kMinLeadInS = 0.040, kMaxLeadInS = 0.400;
  void take_over_from(const Pose& from, double seam_s);
  double lead_in_end_s() const { return lead_in_from_s_ + lead_in_s_; }  // no lead-in: 0
  void own_pose(double t, MotionFrame& out) const;                       // the pose without the lead-in (as planned)
  Contact contact(double t) const;
  Contact contact(const MotionFrame& frame) const;
  // Strings the plucking fingers cross in [t0, t1), measured on the posed fingertips at the planned
  // strokes (a finger that never gets to its string crosses nothing).
  Crossings crossings(double t0, double t1) const;

  // The planned fretted targets (for tests and reports): finger, string, fret, onset.
  struct FretTarget {
    int finger, string, fret;
    double onset_s, end_s;
    bool barre;
    double hand_fret, blend;  // the hand position planned for its event
    // What the schedule and the per-event static solve know (for miss causes):
    double pressed_at_s = 0.0;     // when the finger is planned to be down (> onset_s - press lead: late)
    double released_s = 0.0;       // when it is planned off the string again
    double hand_arrival_s = 0.0;   // when the hand's shift for this event ends (on its min-jerk path)
    double palm_arrival_s = 0.0;   // when the planned palm (wrist) correction for this event arrives
    double settled_miss_mm = 0.0;  // fingertip to press point in the static solve, hand settled and
                                   // the palm free to move: > ~0.5 mm = beyond reach (or the limits)
    bool arm_clamped = false;      // that solve's wrist target was cut short by the arm's joint limits
  };
  const std::vector<FretTarget>& fret_targets() const { return fret_targets_; }
  // Fretboard point of a planned press (after collision adjustment), pad centre.
  FretboardPoint press_point(std::size_t target) const;
  // The fretting hand's frame at time t (during shifts, on its minimum-jerk path), before the
  // planned palm correction.
  HandFrame fretting_hand_at(double t) const;
  // The planned palm (wrist) correction of a hand at time t, fretboard frame (mm).
  FretboardVector palm_offset(Side side, double t) const;

 private:
  // The planners that read the motion's own queries as they plan (motion_schedule.h): the palm
  // (palm.cpp), the held fingers' planes (held_planes.cpp), the joint moves (joint_moves.cpp).
  friend class PalmPlanner;
  friend void plan_held_planes(Motion& motion);
  friend class JointMovePlanner;
  void hand_at(double t, double& fret, double& blend) const;
  FretboardPoint pad_point(const Press& p) const;  // the fingertip pad's centre pressing there
  // The plane (MCP abduction) through the press point with the hand and palm where they are at t.
  double plane_through_press(int finger, const Press& p, double t) const;
  double held_plane_at(const Press& p, double t) const;  // plane_on, or plane_track at t
  // pose(t); `joint_moves` false solves every fretting finger for its fingertip target throughout
  // (what the joint moves' end poses are taken from and checked against).
  void pose_impl(double t, MotionFrame& out, bool joint_moves, bool left_only, bool with_lead_in) const;
  bool joint_move_angles(int finger, double t, std::array<double, 4>& q) const;
  // A fretting finger between presses whose solve leaves its pad lower over the strings than
  // kIdleClearanceMm (its hover point out of reach: a stretch, a palm turned for the others) is
  // solved again for a point that much above where it is, so it presses no string it has no note on.
  static constexpr double kIdleClearanceMm = 4.0;
  void keep_idle_fingers_clear(const PlanePlan* planes, ArmIkJob& job, ArmSolve& res) const;
  // A finger on a joint move (plan_joint_moves: a straight line in joint space, the palm moving
  // under it) whose pad comes lower over the strings than kIdleClearanceMm away from its own spots
  // (the press it lifts from, the one it heads for) is solved, in the plane it moves in, for a point
  // that much above where the move puts it: a lift dragged aslant across the next string.
  void keep_joint_moves_clear(double t, const std::array<bool, kFingers>& in_air, const ArmIkJob& job,
                              MotionFrame& out) const;
  glm::dvec2 palm_turn_deg(Side side, double t) const;
  glm::dmat3 palm_turn_world(const glm::dvec2& turn_deg) const;  // world-frame rotation of a turn
  FingerTarget fretting_target(int finger, double t, double hand_fret, PlanePlan* plane = nullptr) const;
  // Where the fretting hand is along the board at t (fretboard x, y of its knuckle line's middle,
  // moved by the planned palm; z 0): what hovering fingers move with.
  glm::dvec3 hand_ref(double t) const;
  // An arm job for `side` from the given wrist frame, no finger targets yet (`palm_iterations` 0:
  // the wrist stays where asked).
  ArmIkJob arm_job(Side side, const glm::dmat3& hand_rotation_world, const WorldPoint& wrist_world,
                   int palm_iterations = 0) const;
  // The fretting hand's arm job at t (the hand and its planned palm), no finger targets yet.
  ArmIkJob fretting_job(double t) const;
  FingerTarget plucking_target(int finger, double t) const;

  void add_lead_in(double t, Pose& pose) const;

  Skeleton skeleton_;
  Fretboard own_board_;  // a copy: a Motion handed on (a stream's windows) outlives the caller's board
  const Fretboard* board_;
  Scene scene_;
  MotionOptions options_;
  double duration_s_ = 0.0;
  std::vector<FretTarget> fret_targets_;
  Pose lead_in_delta_{};  // take_over_from: the pose's difference at the seam, faded over lead_in_s_
  double lead_in_from_s_ = 0.0, lead_in_s_ = 0.0;
  std::unique_ptr<MotionSchedule> s_;  // the planners' output (motion_schedule.h)
};

}  // namespace gtr::ik
