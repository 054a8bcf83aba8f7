// The motion's schedule: what the planners make, once, from the score and its plan, and what
// Motion's queries read (plain data between the planners, ozz style). Private to src/ik.
#pragma once

#include <array>
#include <cstddef>
#include <utility>
#include <vector>

#include "gtr/core/guitar.h"
#include "gtr/core/score.h"
#include "gtr/fingering/plan.h"
#include "gtr/ik/min_jerk_track.h"
#include "gtr/ik/motion.h"
#include "gtr/ik/scene.h"
#include "gtr/ik/skeleton.h"

namespace gtr::ik {

// The fretting hand along the neck: x its position (the fret under the index), y the wrist's
// blend between the bass-only and the treble-only hand (see Scene::fretting_hand).
using HandKey = MinJerkKey<glm::dvec2>;

struct Press {
  int finger, string, fret;
  bool barre;
  double x_mm, y_mm;  // press point on the board (collision-adjusted)
  double press_start, pressed_at, release_start, release_end;
  double onset, end;
  // The plane (MCP abduction, rad) through the press point when the finger is first down, with the
  // hand and palm where pose(pressed_at) puts them: kept while it holds the note (see PlanePlan).
  double plane_on = 0.0;
  // While it is held and the hand or the palm moves on (for later notes): the plane through the
  // press point as the palm frame moves, followed no faster than the abduction may turn, sampled
  // (time, plane) from pressed_at to release_start. Empty when nothing moves: plane_on throughout.
  std::vector<std::pair<double, double>> plane_track{};
  std::vector<std::size_t> targets{};  // the fret targets it plays (Motion::fret_targets(): a barre's
                                       // strings, a note held on through its repeats)
  // One curled fingertip on two neighbouring strings at one fret (its pad, centred between them,
  // covers string - 1 and string), as players take a two-string partial barre; not flat.
  bool two_strings = false;
};
// How a fretting finger's plane (its MCP abduction) is chosen at t (see fretting_target). Held
// down: the plane it came down in, through the press point (Press::plane_on: exact while the palm
// stays; a palm moving on for a later note drags the held finger rather than twisting it). The
// press points lie near the knuckles' abduction axes (a curled fingertip under its knuckle), where
// the plane through a point turns at v / rho as the palm moves: so the plane is never made to
// follow one. Otherwise: a well-conditioned plane toward its target (measured from
// `plane_behind_mm` behind the knuckle), blended over `plane_blend_s` out of the plane of the
// press it lifts from (`lift_weight`) and into the plane of the press it heads for
// (`press_weight`, 1 when it is down).
struct PlanePlan {
  bool idle = false;  // between two presses (drifting home, heading for the next): off the strings
  bool held = false;
  double held_plane = 0.0;
  double lift_weight = 0.0, lift_plane = 0.0;
  double press_weight = 0.0, press_plane = 0.0;
};
// The planned palm (wrist) correction of a hand.
struct PalmPose {
  glm::dvec3 offset{0.0};  // wrist offset, fretboard frame (mm)
  glm::dvec2 turn{0.0};    // palm turn (deg) about the board normal and the neck axis (fretting hand)
  friend PalmPose operator+(const PalmPose& a, const PalmPose& b) { return {a.offset + b.offset, a.turn + b.turn}; }
  friend PalmPose operator-(const PalmPose& a, const PalmPose& b) { return {a.offset - b.offset, a.turn - b.turn}; }
  friend PalmPose operator*(const PalmPose& a, double s) { return {a.offset * s, a.turn * s}; }
};
struct Stroke {
  double onset;  // the note event's onset
  int finger;    // 0 thumb, 1 i, 2 m, 3 a
  std::array<int, kStrings> strings{};
  int string_count = 0;
  double start, end;    // the stroke's own motion
  double x0, x1, y, z;  // fretboard: across x0 -> x1 at (y, z)
  std::array<double, kStrings> cross_time{};
};

// A stretch of a fretting finger's motion off the string (a lift, a transit, a press) that the
// fingertip-target solve would turn faster than the finger can (see plan_joint_moves): the finger
// moves there on a minimum-jerk path in joint space between the solve's poses at its ends.
using JointMove = MinJerkKey<std::array<double, 4>>;  // MCP abduction, MCP flexion, PIP, DIP (rad)

struct MotionSchedule {
  MinJerkTrack<glm::dvec2> hand;                                          // the fretting hand's shifts (HandKey)
  std::array<MinJerkTrack<PalmPose>, 2> palm;                             // [Side]
  std::array<std::vector<Press>, kFingers> presses;                       // per left finger, by time
  std::array<MinJerkTrack<std::array<double, 4>>, kFingers> joint_moves;  // per left finger, disjoint (JointMove)
  std::array<std::vector<Stroke>, 4> strokes;                             // per right finger, by time
  std::vector<std::pair<int, std::size_t>> fret_target_press;             // per fret target: (finger, index in presses)
  std::array<glm::dvec3, kFingers> pluck_rest_fretboard{};                // relaxed right fingertips
  HandFrame plucking_hand;
};

// The planners, in the order Motion::Motion runs them; each a free function over plain data, in a
// file of its own where it has been moved out of motion.cpp.

// Hand shifts (hand_shifts.cpp): the fretting hand's position and wrist blend over time, each
// shift a minimum-jerk move timed to arrive press_s + press_lead_s (less press_during_shift_s)
// before its event but never faster than the hand's limits (and the wrist's speed for the blend):
// late when there is not time, leaving right after the previous onset. Open strings leave the hand
// where it is; events within palm_group_s in one position are placed for at the first.
// `event_arrival[e]`: when the hand has arrived at the fret of event e (-1e9 for none yet).
struct HandShifts {
  MinJerkTrack<glm::dvec2> hand;  // HandKey: x the position, y the blend; never empty
  std::vector<double> event_arrival;
};
HandShifts plan_hand_shifts(const Score& score, const fingering::Plan& plan,
                            const std::vector<std::vector<std::size_t>>& events, const Scene& scene,
                            const Skeleton& skeleton, const MotionOptions& options);

// Fretting presses (presses.cpp), on the hand's shifts (schedule.hand, with plan_hand_shifts' arrivals):
// one press per fretted note (a barre: one for its strings), down press_lead_s before its onset or
// as soon after the hand's arrival as it can be; pads on neighbouring strings moved apart; a note
// repeated with no time to lift held through; each held until its note ends, its string's next
// pluck, the hand's leaving or its finger's next press (which is late when the finger cannot travel
// in time), lifted in lift_s. Fills schedule.presses, schedule.fret_target_press and `fret_targets` (one per
// fretted note, with the times the schedule knows).
void plan_presses(const Score& score, const fingering::Plan& plan, const std::vector<std::vector<std::size_t>>& events,
                  const std::vector<double>& event_arrival, const Fretboard& board, const Scene& scene,
                  const MotionOptions& options, MotionSchedule& schedule,
                  std::vector<Motion::FretTarget>& fret_targets);

// Plucking strokes (strokes.cpp): per right finger (0 thumb, 1 i, 2 m, 3 a), sorted by start. The
// thumb takes the strings the plan gives it, i m a the others (one treble finger given two strings of
// a chord: spread over i m a from the lowest string); each stroke is a minimum-jerk sweep across its
// strings whose first crossing is at the onset; one finger with several strings of a chord sweeps
// them in order, about strum_spread_s apart. `events`: fingering::group_events(score).
std::array<std::vector<Stroke>, 4> plan_strokes(const Score& score, const fingering::Plan& plan,
                                                const std::vector<std::vector<std::size_t>>& events,
                                                const Fretboard& board, const Scene& scene,
                                                const MotionOptions& options);

// The palm (palm.cpp), after the presses and strokes: at each onset (`onsets`, one per event) a
// static arm solve of each hand places the wrist (and, where the fingers still cannot reach, turns
// the palm) so the fingers playing it reach; fills schedule.palm with minimum-jerk moves between
// those placements, and each fret target's settled_miss_mm, arm_clamped and palm_arrival_s.
void plan_palm(Motion& motion, const std::vector<double>& onsets);

// Held fingers off the palm's moves (presses.cpp), after the palm: a press held while the palm
// moves on for a later event it is not held through (its finger's next press, another finger's
// note) lifts before that move takes the palm more than 1 mm off where it was (the held
// fingertip would be dragged along its string and across the next one while still pressing: the
// built-in piece at 26.7 s). Moves its release_start, release_end and its fret targets' released_s
// earlier, never before the note has been plucked.
void lift_held_off_palm_moves(const MinJerkTrack<PalmPose>& palm, const MotionOptions& options,
                              MotionSchedule& schedule, std::vector<Motion::FretTarget>& fret_targets);

// The held fingers' planes (held_planes.cpp), after each press's plane_on: a held finger keeps the
// plane it came down in while the palm stays; where the hand or the palm moves on during the hold,
// the plane follows the one through the press point, no faster than 70 % of the abduction's top
// speed (Press::plane_track).
void plan_held_planes(Motion& motion);

// The joint moves (joint_moves.cpp), last: where the fingertip-target solve would turn a fretting
// finger's joint faster than it can off the string, a minimum-jerk move in joint space between the
// solve's own poses (schedule.joint_moves), so presses stay where and when the schedule has them.
void plan_joint_moves(Motion& motion);

}  // namespace gtr::ik
