#include "gtr/ik/motion.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <numbers>
#include <unordered_map>

#include "motion_schedule.h"

namespace gtr::ik {

namespace {

glm::dvec3 lerp(const glm::dvec3& a, const glm::dvec3& b, double s) { return a + (b - a) * s; }

}  // namespace

Motion::Motion(const Score& score, const fingering::Plan& plan, const Fretboard& board, const Anthropometry& body,
               const MotionOptions& options, const GuitarPlacement& guitar, const HandPlacement& hands)
    : skeleton_(body),
      own_board_(board),
      board_(&own_board_),
      scene_(skeleton_, own_board_, guitar, hands),
      options_(options),
      s_(std::make_unique<MotionSchedule>()) {
  const MotionOptions& o = options_;
  const auto events = fingering::group_events(score);
  const std::size_t n_notes = std::min(score.notes.size(), plan.notes.size());
  for (std::size_t i = 0; i < n_notes; ++i)
    duration_s_ = std::max(duration_s_, score.notes[i].onset_s + score.notes[i].duration_s);
  duration_s_ = std::max(duration_s_, score.length_s);

  // --- Hand shifts -------------------------------------------------------------------------
  HandShifts shifts = plan_hand_shifts(score, plan, events, scene_, skeleton_, o);
  s_->hand = std::move(shifts.hand);
  const std::vector<double>& event_arrival = shifts.event_arrival;

  // --- Fretting presses ---------------------------------------------------------------------
  plan_presses(score, plan, events, event_arrival, board, scene_, o, *s_, fret_targets_);

  // --- Plucking strokes ---------------------------------------------------------------------
  s_->strokes = plan_strokes(score, plan, events, board, scene_, o);

  // The plucking hand stays put; its relaxed fingertips are where strokes start from and end at.
  s_->plucking_hand = scene_.plucking_hand();
  Pose rest;
  solve_arm(skeleton_, Side::kRight, s_->plucking_hand.rotation, s_->plucking_hand.wrist,
            scene_.elbow_hint(Side::kRight), rest);
  skeleton_.relax_fingers(rest, Side::kRight);
  PoseState st;
  skeleton_.forward(rest, st);
  for (int f = 0; f < kFingers; ++f)
    s_->pluck_rest_fretboard[static_cast<std::size_t>(f)] =
        scene_.to_fretboard(WorldPoint(st.tip_world_mm[1][static_cast<std::size_t>(f)])).mm;

  std::vector<double> onsets;
  onsets.reserve(events.size());
  for (const auto& ev : events) onsets.push_back(score.notes[ev[0]].onset_s);
  plan_palm(*this, onsets);
  lift_held_off_palm_moves(s_->palm[static_cast<std::size_t>(Side::kLeft)], o, *s_, fret_targets_);

  // Each press's plane, as pose(pressed_at) computes it (so the plane is continuous there).
  for (int f = 1; f < kFingers; ++f)
    for (Press& p : s_->presses[static_cast<std::size_t>(f)]) p.plane_on = plane_through_press(f, p, p.pressed_at);
  plan_held_planes(*this);
  plan_joint_moves(*this);
}

Motion::~Motion() = default;

FretboardPoint Motion::pad_point(const Press& p) const {
  return FretboardPoint(p.x_mm, p.y_mm, options_.fret_height_mm + options_.fingertip_radius_mm);
}

double Motion::plane_through_press(int finger, const Press& p, double t) const {
  const ArmIkJob job = fretting_job(t);
  Pose pose;
  solve_arm(skeleton_, Side::kLeft, job.hand_rotation_world, job.wrist_world, job.elbow_hint_world, pose);
  glm::dmat3 g;
  glm::dvec3 w;
  wrist_frame(skeleton_, Side::kLeft, pose, g, w);
  return finger_plane_rad(skeleton_, Side::kLeft, finger, g, w, scene_.to_world(pad_point(p)).mm);
}

double Motion::held_plane_at(const Press& p, double t) const {
  const auto& k = p.plane_track;
  if (k.empty()) return p.plane_on;
  if (t <= k.front().first) return k.front().second;
  if (t >= k.back().first) return k.back().second;
  auto it =
      std::upper_bound(k.begin(), k.end(), t, [](double v, const std::pair<double, double>& s) { return v < s.first; });
  const auto& [t1, q1] = *it;
  const auto& [t0, q0] = *(it - 1);
  return q0 + (q1 - q0) * (t - t0) / std::max(1e-9, t1 - t0);
}

ArmIkJob Motion::arm_job(Side side, const glm::dmat3& hand_rotation_world, const WorldPoint& wrist_world,
                         int palm_iterations) const {
  ArmIkJob job;
  job.skeleton = &skeleton_;
  job.side = side;
  job.hand_rotation_world = hand_rotation_world;
  job.wrist_world = wrist_world;
  job.solver = options_.finger_solver;
  job.palm_iterations = palm_iterations;
  job.elbow_hint_world = scene_.elbow_hint(side);
  job.memo = options_.solve_memo.get();
  return job;
}

ArmIkJob Motion::fretting_job(double t) const {
  double fret, blend;
  hand_at(t, fret, blend);
  const HandFrame h = scene_.fretting_hand(fret, blend);
  // The palm correction is planned (plan_palm), not searched per query.
  return arm_job(Side::kLeft, palm_turn_world(palm_turn_deg(Side::kLeft, t)) * h.rotation,
                 WorldPoint(h.wrist.mm + scene_.world_from_fretboard()(palm_offset(Side::kLeft, t)).v));
}

FretboardVector Motion::palm_offset(Side side, double t) const {
  return FretboardVector(s_->palm[static_cast<std::size_t>(side)].at(t, PalmPose{}).offset);
}

glm::dvec2 Motion::palm_turn_deg(Side side, double t) const {
  return s_->palm[static_cast<std::size_t>(side)].at(t, PalmPose{}).turn;
}

glm::dmat3 Motion::palm_turn_world(const glm::dvec2& turn_deg) const {
  const glm::dmat3& m = scene_.world_from_fretboard().linear;
  return axis_angle(m[2], turn_deg.x * std::numbers::pi / 180.0) *
         axis_angle(m[1], turn_deg.y * std::numbers::pi / 180.0);
}

glm::dvec3 Motion::hand_ref(double t) const {
  double fret, blend;
  hand_at(t, fret, blend);
  const double y = scene_.knuckle_y_mm(fret);
  return glm::dvec3(board_->string_x_mm(1, y), y, 0.0) + glm::dvec3(glm::dvec2(palm_offset(Side::kLeft, t).v), 0.0);
}

FretboardPoint Motion::press_point(std::size_t target) const {
  const auto [finger, k] = s_->fret_target_press[target];
  return pad_point(s_->presses[static_cast<std::size_t>(finger)][k]);
}

HandFrame Motion::fretting_hand_at(double t) const {
  double fret, blend;
  hand_at(t, fret, blend);
  return scene_.fretting_hand(fret, blend);
}

void Motion::hand_at(double t, double& fret, double& blend) const {
  const glm::dvec2 h = s_->hand.at(t, s_->hand.front().from);
  fret = h.x;
  blend = h.y;
}

FingerTarget Motion::fretting_target(int finger, double t, double hand_fret, PlanePlan* plane) const {
  const MotionOptions& o = options_;
  const auto& list = s_->presses[static_cast<std::size_t>(finger)];
  const double pad = o.fingertip_radius_mm;
  auto hover = [&](double x, double y) { return glm::dvec3(x, y, scene_.string_height_mm(y) + pad + o.hover_mm); };
  // Idle: over the finger's home fret, moved along the board with the planned palm (but never lower
  // than hovering), so that it stays within the reach of the hand that moved.
  const glm::dvec3 palm = palm_offset(Side::kLeft, t).v;
  auto home = [&]() {
    const double fret = std::max(1.0, hand_fret + finger - 1);
    const double y = scene_.fret_y_mm(fret) - 0.25 * (scene_.fret_y_mm(fret) - scene_.fret_y_mm(fret - 1.0)) + palm.y;
    return hover(0.5 * (board_->string_x_mm(3, y) + board_->string_x_mm(4, y)) + palm.x, y);
  };
  FingerTarget out;
  // A finger on its way to, on, or lifting from a target may pull the palm when it cannot reach
  // (from the start of its travel, so the palm's shift builds up smoothly rather than jumping at
  // the press); a finger drifting home only hovers.
  out.goal = FingerGoal::kPress;
  auto it = std::upper_bound(list.begin(), list.end(), t, [](double v, const Press& p) { return v < p.press_start; });
  const Press* cur = it == list.begin() ? nullptr : &*(it - 1);
  const Press* next = it == list.end() ? nullptr : &*it;
  glm::dvec3 at;
  if (cur && t < cur->release_end) {
    const glm::dvec3 P(cur->x_mm, cur->y_mm, o.fret_height_mm + pad), H = hover(cur->x_mm, cur->y_mm);
    out.flat = cur->barre;
    // A barre lies along the fret wire, from beyond string 1 toward its tip on the barre's last string.
    if (cur->barre) out.line_dir_world = scene_.world_from_fretboard().linear * glm::dvec3(-1.0, 0.0, 0.0);
    // A note about to end lets go of the palm gradually, so the next press can take it.
    constexpr double kLetGo = 0.06;
    out.weight = 1.0 - min_jerk((t - (cur->release_start - kLetGo)) / kLetGo);
    if (t < cur->pressed_at) {
      // With the hand (a press may begin before the hand's shift or the palm's move ends).
      at = lerp(H, P, min_jerk((t - cur->press_start) / (cur->pressed_at - cur->press_start))) + hand_ref(t) -
           hand_ref(cur->pressed_at);
    } else if (t < cur->release_start) {
      at = P;
    } else {
      at = lerp(P, H, min_jerk((t - cur->release_start) / std::max(1e-6, cur->release_end - cur->release_start)));
      out.goal = FingerGoal::kHover;
    }

  } else {
    // Between presses: drift home after a release, then anticipate: travel to hover over the
    // next target so as to be there when its press starts.
    glm::dvec3 from = home();
    // The drift home takes as long as a fingertip transit of that distance (after a hand shift home
    // can be far from the last press).
    const double drift_s =
        cur ? std::max(0.15, o.limits.finger_travel_s(glm::length(home() - hover(cur->x_mm, cur->y_mm)))) : 0.15;
    // Points on the board off the press being held are taken along with the hand as it moves on
    // (a finger travels with its hand during a shift: aiming at the board instead, the fingertip
    // would sweep past its knuckle at the hand's speed).
    const glm::dvec3 with_hand = hand_ref(t);
    auto lifted_from = [&]() { return hover(cur->x_mm, cur->y_mm) + with_hand - hand_ref(cur->release_end); };
    if (cur) from = lerp(lifted_from(), from, min_jerk((t - cur->release_end) / drift_s));
    at = from;
    out.goal = FingerGoal::kHover;
    if (next) {
      const glm::dvec3 to = hover(next->x_mm, next->y_mm) + with_hand - hand_ref(next->pressed_at);
      double d = glm::length(to - home());
      if (cur) d = std::max(d, glm::length(to - hover(cur->x_mm, cur->y_mm)));
      // Not before the last lift has ended (the schedule leaves at least this long when it can):
      // starting earlier would make the target jump at the end of the lift.
      const double start = std::max(next->press_start - o.limits.finger_travel_s(d), cur ? cur->release_end : -1e9);
      const double T = std::max(1e-3, next->press_start - start);
      if (t >= start) {
        // Where the drift was when the anticipation began, so the path stays continuous.
        glm::dvec3 p0 = home();
        if (cur) p0 = lerp(lifted_from(), p0, min_jerk((start - cur->release_end) / drift_s));
        at = lerp(p0, to, min_jerk((t - start) / T));
        out.goal = FingerGoal::kPress;
        out.weight = min_jerk((t - start) / T);
      }
    }
  }
  out.tip_world = scene_.to_world(FretboardPoint(at));
  if (plane) {
    // The press it lifts from (released or lifting) and the one it heads for (or is held on).
    const Press* prev = cur && t >= cur->pressed_at ? cur : (cur && it - 1 != list.begin() ? &*(it - 2) : nullptr);
    const Press* to = cur && t < cur->pressed_at ? cur : next;
    *plane = {};
    plane->idle = !(cur && t < cur->release_end);
    plane->held = cur && t >= cur->pressed_at && t < cur->release_start;
    if (plane->held) plane->held_plane = held_plane_at(*cur, t);
    const double W = o.plane_blend_s;
    if (prev && !plane->held) {
      plane->lift_plane = held_plane_at(*prev, prev->release_start);
      plane->lift_weight = 1.0 - min_jerk((t - prev->release_start) / W);
    }
    if (to && !plane->held) {
      // From the lift of the press before (its plane must be whole there) to being down on this one.
      const double b0 = std::max(to->pressed_at - W, prev ? prev->release_start : -1e9);
      plane->press_plane = to->plane_on;
      plane->press_weight = to->pressed_at > b0 ? min_jerk((t - b0) / (to->pressed_at - b0)) : 1.0;
    }
  }
  return out;
}

FingerTarget Motion::plucking_target(int finger, double t) const {
  const MotionOptions& o = options_;
  FingerTarget out;
  if (finger > 3) return out;
  const auto& list = s_->strokes[static_cast<std::size_t>(finger)];
  // The relaxed fingertip moves with the planned palm, so a finger coming to rest or leaving it never
  // aims at a point its moved hand cannot reach (its nearest pose would jump between frames).
  const glm::dvec3 rest = s_->pluck_rest_fretboard[static_cast<std::size_t>(finger)] + palm_offset(Side::kRight, t).v;
  auto it = std::upper_bound(list.begin(), list.end(), t, [](double v, const Stroke& s) { return v < s.start; });
  const Stroke* cur = it == list.begin() ? nullptr : &*(it - 1);
  const Stroke* next = it == list.end() ? nullptr : &*it;
  glm::dvec3 at;
  if (cur && t <= cur->end) {
    const double s = min_jerk((t - cur->start) / (cur->end - cur->start));
    at = glm::dvec3(cur->x0 + (cur->x1 - cur->x0) * s, cur->y, cur->z);
    out.goal = FingerGoal::kPress;  // may pull the plucking palm when the stroke is out of reach
  } else {
    const glm::dvec3 after = cur ? glm::dvec3(cur->x1, cur->y, cur->z + o.hover_mm) : rest;
    const double since = cur ? t - cur->end : 1e9;
    if (next && next->start - t <= o.approach_s) {
      // Approach the next stroke's start from wherever the recovery was.
      const double a0 = next->start - o.approach_s;
      glm::dvec3 p0 = cur ? lerp(after, rest, min_jerk((a0 - cur->end) / o.approach_s)) : rest;
      if (cur && a0 < cur->end) p0 = glm::dvec3(cur->x1, cur->y, cur->z);
      const double a_start = std::max(a0, cur ? cur->end : a0);
      const glm::dvec3 target(next->x0, next->y, next->z);
      at = lerp(p0, target, min_jerk((t - a_start) / std::max(1e-6, next->start - a_start)));
      out.goal = FingerGoal::kHover;
    } else if (since <= o.approach_s) {
      at = lerp(glm::dvec3(cur->x1, cur->y, cur->z), rest, min_jerk(since / o.approach_s));
      out.goal = FingerGoal::kHover;
    } else {
      return out;  // relaxed
    }
  }
  out.tip_world = scene_.to_world(FretboardPoint(at));
  return out;
}

void Motion::pose(double t, MotionFrame& out) const { pose_impl(t, out, true, false, true); }
void Motion::own_pose(double t, MotionFrame& out) const { pose_impl(t, out, true, false, false); }

void Motion::pose_impl(double t, MotionFrame& out, bool joint_moves, bool left_only, bool with_lead_in) const {
  out.time_s = t;
  out.pose = Pose{};
  double fret, blend;
  hand_at(t, fret, blend);
  std::array<bool, kFingers> in_air{};
  for (int s = 0; s < (left_only ? 1 : 2); ++s) {
    const Side side = static_cast<Side>(s);
    auto& targets = out.targets[static_cast<std::size_t>(s)];
    std::array<PlanePlan, kFingers> planes{};
    for (int f = 0; f < kFingers; ++f)
      targets[static_cast<std::size_t>(f)] =
          side == Side::kLeft
              ? (f == 0 ? FingerTarget{} : fretting_target(f, t, fret, &planes[static_cast<std::size_t>(f)]))
              : plucking_target(f, t);
    ArmIkJob job;
    if (side == Side::kLeft) {
      job = fretting_job(t);
      // Each fretting finger's plane from the palm frame at t (see PlanePlan): the same arm solve the
      // job starts with.
      solve_arm(skeleton_, side, job.hand_rotation_world, job.wrist_world, job.elbow_hint_world, out.pose);
      glm::dmat3 g;
      glm::dvec3 w;
      wrist_frame(skeleton_, side, out.pose, g, w);
      for (int f = 1; f < kFingers; ++f) {
        const PlanePlan& pl = planes[static_cast<std::size_t>(f)];
        FingerTarget& ft = targets[static_cast<std::size_t>(f)];
        if (ft.goal == FingerGoal::kRelaxed) continue;
        ft.fixed_plane = true;
        if (pl.held) {
          ft.plane_abduction_rad = pl.held_plane;
          continue;
        }
        double phi = finger_plane_rad(skeleton_, side, f, g, w, ft.tip_world.mm, options_.plane_behind_mm);
        if (pl.lift_weight > 0.0) phi += pl.lift_weight * (pl.lift_plane - phi);
        if (pl.press_weight > 0.0) phi += pl.press_weight * (pl.press_plane - phi);
        ft.plane_abduction_rad = phi;
      }
    } else {
      // The palm correction is planned (plan_palm), not searched per query.
      job = arm_job(side, s_->plucking_hand.rotation,
                    WorldPoint(s_->plucking_hand.wrist.mm + scene_.world_from_fretboard()(palm_offset(side, t)).v));
    }
    job.fingers = targets;
    job.pose = &out.pose;
    ArmSolve& res = out.solve[static_cast<std::size_t>(s)];
    job.result = &res;
    job.Run();
    if (side == Side::kLeft) {
      // A fretting finger that cannot get to its target (out of reach from where the hand is) is
      // held up off the strings rather than left pressing whatever string its nearest pose lands
      // on: its target rises with its miss (continuously, so joint speeds stay bounded).
      const glm::dvec3 up = scene_.world_from_fretboard().linear[2];
      bool lifted = false;
      for (int f = 1; f < kFingers; ++f) {
        const double d = res.fingers[static_cast<std::size_t>(f)].distance_mm;
        if (targets[static_cast<std::size_t>(f)].goal == FingerGoal::kRelaxed || d <= 2.5) continue;
        job.fingers[static_cast<std::size_t>(f)].tip_world.mm +=
            up * std::min(options_.hover_mm + 4.0, 1.5 * (d - 2.5));
        // In the plane it was aiming in: the raised target must not turn the plane.
        job.fingers[static_cast<std::size_t>(f)].fixed_plane = true;
        job.fingers[static_cast<std::size_t>(f)].plane_abduction_rad =
            res.fingers[static_cast<std::size_t>(f)].plane_abduction_rad;
        lifted = true;
      }
      if (lifted) {
        job.Run();
        for (int f = 1; f < kFingers; ++f)
          res.fingers[static_cast<std::size_t>(f)].distance_mm =
              targets[static_cast<std::size_t>(f)].goal == FingerGoal::kRelaxed
                  ? 0.0
                  : glm::length(res.fingers[static_cast<std::size_t>(f)].tip_world.mm -
                                targets[static_cast<std::size_t>(f)].tip_world.mm);
      }
      keep_idle_fingers_clear(planes.data(), job, res);
      // Where the fingertip-target solve would turn a finger too fast, it moves in joint space.
      if (joint_moves)
        for (int f = 1; f < kFingers; ++f) {
          std::array<double, 4> q{};
          if (!joint_move_angles(f, t, q)) continue;
          in_air[static_cast<std::size_t>(f)] = true;
          out.pose.q[static_cast<std::size_t>(finger_joint(side, f, 0))] = {q[0], q[1], 0.0};
          out.pose.q[static_cast<std::size_t>(finger_joint(side, f, 1))] = {q[2], 0.0, 0.0};
          out.pose.q[static_cast<std::size_t>(finger_joint(side, f, 2))] = {q[3], 0.0, 0.0};
        }
      if (joint_moves) keep_joint_moves_clear(t, in_air, job, out);
    }
  }
  const bool lead_in =
      with_lead_in && joint_moves && !left_only && t >= lead_in_from_s_ && t < lead_in_from_s_ + lead_in_s_;
  if (lead_in) add_lead_in(t, out.pose);
  skeleton_.forward(out.pose, out.state);
  // Where the finger is not where the solve put it (a joint move, the lead-in), the solve's report
  // follows the pose.
  for (int s = 0; s < (lead_in ? 2 : 1); ++s)
    for (int f = s == 0 ? 1 : 0; f < kFingers; ++f) {
      const auto S = static_cast<std::size_t>(s), F = static_cast<std::size_t>(f);
      if (!in_air[F] && !lead_in) continue;
      FingerSolve& fs = out.solve[S].fingers[F];
      fs.tip_world = WorldPoint(out.state.tip_world_mm[S][F]);
      if (out.targets[S][F].goal == FingerGoal::kRelaxed) continue;
      fs.distance_mm = glm::length(fs.tip_world.mm - out.targets[S][F].tip_world.mm);
      fs.reached = fs.distance_mm <= 0.5;
    }
}

void Motion::take_over_from(const Pose& from, double seam_s) {
  MotionFrame own;
  own_pose(seam_s, own);
  double longest = kMinLeadInS;
  for (int j = 0; j < kJoints; ++j) {
    const JointDef& d = skeleton_.joint(j);
    for (int k = 0; k < d.dof_count; ++k) {
      const auto J = static_cast<std::size_t>(j), K = static_cast<std::size_t>(k);
      lead_in_delta_.q[J][K] = from.q[J][K] - own.pose.q[J][K];
      if (d.max_speed_rad_s > 0.0)
        longest = std::max(
            longest, kMinJerkPeakSpeed * std::abs(lead_in_delta_.q[J][K]) / (kLeadInSpeedShare * d.max_speed_rad_s));
    }
  }
  lead_in_from_s_ = seam_s;
  lead_in_s_ = std::min(longest, kMaxLeadInS);
}

void Motion::add_lead_in(double t, Pose& pose) const {
  const double keep = 1.0 - min_jerk((t - lead_in_from_s_) / lead_in_s_);
  for (int j = 0; j < kJoints; ++j) {
    const JointDef& d = skeleton_.joint(j);
    for (int k = 0; k < d.dof_count; ++k) {
      double& q = pose.q[static_cast<std::size_t>(j)][static_cast<std::size_t>(k)];
      // Both poses are within the joint's range; the sum may not be where this one nears a limit.
      q = std::clamp(q + keep * lead_in_delta_.q[static_cast<std::size_t>(j)][static_cast<std::size_t>(k)],
                     d.dof[static_cast<std::size_t>(k)].min_rad, d.dof[static_cast<std::size_t>(k)].max_rad);
    }
  }
}

void Motion::keep_idle_fingers_clear(const PlanePlan* planes, ArmIkJob& job, ArmSolve& res) const {
  const glm::dvec3 up = scene_.world_from_fretboard().linear[2];
  std::array<bool, kFingers> raised{};
  std::array<glm::dvec3, kFingers> aim{};
  bool any = false;
  for (int f = 1; f < kFingers; ++f) {
    const auto F = static_cast<std::size_t>(f);
    if (!planes[F].idle || job.fingers[F].goal == FingerGoal::kRelaxed) continue;
    const glm::dvec3 tip = scene_.to_fretboard(res.fingers[F].tip_world).mm;
    const double clearance = tip.z - options_.fingertip_radius_mm - scene_.string_height_mm(tip.y);
    if (clearance >= kIdleClearanceMm) continue;
    // From where it is, straight up by what it lacks (continuous in its pose, so no joint jumps),
    // in the plane it was solved in.
    aim[F] = job.fingers[F].tip_world.mm;
    job.fingers[F].tip_world = WorldPoint(res.fingers[F].tip_world.mm + up * (kIdleClearanceMm - clearance));
    job.fingers[F].fixed_plane = true;
    job.fingers[F].plane_abduction_rad = res.fingers[F].plane_abduction_rad;
    raised[F] = any = true;
  }
  if (!any) return;
  std::array<double, kFingers> distance{};
  for (std::size_t f = 0; f < kFingers; ++f) distance[f] = res.fingers[f].distance_mm;
  job.Run();
  // The report stays against each finger's own target (the raised one is only a means).
  for (std::size_t f = 0; f < kFingers; ++f)
    res.fingers[f].distance_mm = raised[f] ? glm::length(res.fingers[f].tip_world.mm - aim[f]) : distance[f];
}

void Motion::keep_joint_moves_clear(double t, const std::array<bool, kFingers>& in_air, const ArmIkJob& job,
                                    MotionFrame& out) const {
  if (std::find(in_air.begin(), in_air.end(), true) == in_air.end()) return;
  // Near its own spots a pad is on its own string (lifting, pressing): the clearance asked for
  // grows from nothing there to kIdleClearanceMm over a few mm, so the correction starts smoothly.
  constexpr double kOwnSpotMm = 2.0, kRampMm = 3.0;
  skeleton_.forward(out.pose, out.state);
  const glm::dvec3 up = scene_.world_from_fretboard().linear[2];
  for (int f = 1; f < kFingers; ++f) {
    const auto F = static_cast<std::size_t>(f);
    if (!in_air[F]) continue;
    const glm::dvec3 tip = scene_.to_fretboard(WorldPoint(out.state.tip_world_mm[0][F])).mm;
    const double clearance = tip.z - options_.fingertip_radius_mm - scene_.string_height_mm(tip.y);
    if (clearance >= kIdleClearanceMm) continue;
    const auto& list = s_->presses[F];
    auto it = std::upper_bound(list.begin(), list.end(), t, [](double v, const Press& p) { return v < p.press_start; });
    double near = 1e9;
    if (it != list.begin()) near = std::hypot(tip.x - (it - 1)->x_mm, tip.y - (it - 1)->y_mm);
    if (it != list.end()) near = std::min(near, std::hypot(tip.x - it->x_mm, tip.y - it->y_mm));
    const double need = kIdleClearanceMm * std::clamp((near - kOwnSpotMm) / kRampMm, 0.0, 1.0);
    if (clearance >= need) continue;
    ArmIkJob one = job;
    one.fingers = {};
    FingerTarget& ft = one.fingers[F];
    ft.goal = FingerGoal::kHover;
    ft.tip_world = WorldPoint(out.state.tip_world_mm[0][F] + up * (need - clearance));
    ft.fixed_plane = true;
    ft.plane_abduction_rad = out.pose.q[static_cast<std::size_t>(finger_joint(Side::kLeft, f, 0))][0];
    Pose tmp = out.pose;
    ArmSolve r;
    one.pose = &tmp;
    one.result = &r;
    one.Run();
    for (int k = 0; k < 3; ++k) {
      const auto J = static_cast<std::size_t>(finger_joint(Side::kLeft, f, k));
      out.pose.q[J] = tmp.q[J];
    }
  }
}

bool Motion::joint_move_angles(int finger, double t, std::array<double, 4>& q) const {
  const JointMove* m = s_->joint_moves[static_cast<std::size_t>(finger)].key_at(t);
  if (!m || t >= m->t1) return false;
  q = m->at(t);
  return true;
}

Contact Motion::contact(double t) const { return contact(pose(t)); }

Contact Motion::contact(const MotionFrame& frame) const {
  const MotionOptions& o = options_;
  Contact c;
  c.time_s = frame.time_s;
  const double pad = o.fingertip_radius_mm;
  auto fret_space = [&](double y) {
    if (y <= scene_.fret_y_mm(0)) return 0;
    for (int n = 1; n <= board_->max_fret(); ++n)
      if (y <= scene_.fret_y_mm(n)) return n;
    return board_->max_fret() + 1;
  };
  auto record = [&](int string, int finger, int fret, PressState state, double dist) {
    StringContact& sc = c.strings[static_cast<std::size_t>(string - 1)];
    const bool better = state > sc.state || (state == sc.state && fret > sc.fret);
    if (!better) return;
    sc = {finger, fret, state, dist};
  };
  for (int f = 1; f < kFingers; ++f) {
    const auto& list = s_->presses[static_cast<std::size_t>(f)];
    auto it = std::upper_bound(list.begin(), list.end(), frame.time_s,
                               [](double v, const Press& p) { return v < p.press_start; });
    const Press* cur = (it != list.begin() && frame.time_s < (it - 1)->release_end) ? &*(it - 1) : nullptr;
    auto check_point = [&](const glm::dvec3& p, bool tip) {
      int best = 1;
      double best_d = 1e9;
      for (int s = 1; s <= kStrings; ++s) {
        const double d = std::abs(p.x - board_->string_x_mm(s, p.y));
        if (d < best_d) best_d = d, best = s;
      }
      const double half_spacing = 0.5 * (board_->string_x_mm(1, p.y) - board_->string_x_mm(2, p.y));
      if (best_d > half_spacing) return;
      const double bottom = p.z - pad;
      PressState state = PressState::kNone;
      if (bottom <= o.fret_height_mm + o.press_tolerance_mm)
        state = PressState::kPressing;
      else if (bottom <= scene_.string_height_mm(p.y))
        state = PressState::kTouching;
      if (state == PressState::kNone) return;
      const bool on_pair = tip && cur && cur->two_strings && (best == cur->string || best == cur->string - 1);
      double dist = -1.0;
      if (tip && cur && (cur->string == best || on_pair))
        dist = glm::length(p - glm::dvec3(cur->x_mm, cur->y_mm, o.fret_height_mm + pad));
      record(best, f, fret_space(p.y), state, dist);
      // A pad between two strings presses the other one too while that string lies under it.
      if (on_pair) {
        const int other = best == cur->string ? cur->string - 1 : cur->string;
        if (std::abs(p.x - board_->string_x_mm(other, p.y)) <= pad) record(other, f, fret_space(p.y), state, dist);
      }
    };
    const glm::dvec3 tip = scene_.to_fretboard(WorldPoint(frame.state.tip_world_mm[0][static_cast<std::size_t>(f)])).mm;
    check_point(tip, true);
    if (cur && cur->barre) {
      // The flat index presses every string its phalanges lie on (string 1 lies under the proximal one).
      auto joint_at = [&](int k) {
        return scene_
            .to_fretboard(
                WorldPoint(frame.state.world_position_mm[static_cast<std::size_t>(finger_joint(Side::kLeft, f, k))]))
            .mm;
      };
      const glm::dvec3 m = joint_at(0), a = joint_at(1), b = joint_at(2);
      for (int s = 1; s < cur->string; ++s)
        for (const auto& [p0, p1] : {std::pair{m, a}, std::pair{a, b}, std::pair{b, tip}}) {
          const double xs0 = board_->string_x_mm(s, p0.y), xs1 = board_->string_x_mm(s, p1.y);
          const double d0 = p0.x - xs0, d1 = p1.x - xs1;
          if (d0 * d1 > 0 || d0 == d1) continue;
          check_point(lerp(p0, p1, d0 / (d0 - d1)), false);
        }
    }
  }
  return c;
}

Crossings Motion::crossings(double t0, double t1) const {
  Crossings out;
  const double pad = options_.fingertip_radius_mm;
  MotionFrame a, b;
  for (int f = 0; f < 4; ++f) {
    const auto& list = s_->strokes[static_cast<std::size_t>(f)];
    auto it =
        std::lower_bound(list.begin(), list.end(), t0 - 1.0, [](const Stroke& s, double v) { return s.start < v; });
    for (; it != list.end() && it->start < t1; ++it) {
      for (int j = 0; j < it->string_count; ++j) {
        const double tc = it->cross_time[static_cast<std::size_t>(j)];
        if (tc < t0 || tc >= t1 || out.count >= Crossings::kMax) continue;
        const int string = it->strings[static_cast<std::size_t>(j)];
        const double dt = std::min(0.25 * (it->end - it->start), 0.5 * options_.strum_spread_s + 1e-3);
        auto tip_at = [&](double t, MotionFrame& fr) {
          pose(t, fr);
          return scene_.to_fretboard(WorldPoint(fr.state.tip_world_mm[1][static_cast<std::size_t>(f)])).mm;
        };
        auto side_of = [&](const glm::dvec3& q) { return q.x - board_->string_x_mm(string, q.y); };
        double ta = tc - dt, tb = tc + dt;
        glm::dvec3 pa = tip_at(ta, a), pb = tip_at(tb, b);
        double da = side_of(pa), db = side_of(pb);
        // A fingertip lagging its stroke (reach, palm) crosses later or earlier than planned: widen
        // the window over the stroke, then narrow the bracket down again to where it really crosses.
        for (double w = 2 * dt; (da * db > 0 || da == db) && w <= 0.5 * (it->end - it->start) + 0.01; w *= 2) {
          ta = tc - w, tb = tc + w;
          pa = tip_at(ta, a), pb = tip_at(tb, b);
          da = side_of(pa), db = side_of(pb);
          if (da * db > 0 || da == db) continue;
          while (tb - ta > 2 * dt) {
            const double tm = 0.5 * (ta + tb);
            const glm::dvec3 pm = tip_at(tm, a);
            const double dm = side_of(pm);
            if (da * dm <= 0 && da != dm)
              tb = tm, pb = pm, db = dm;
            else
              ta = tm, pa = pm, da = dm;
          }
        }
        if (da * db > 0 || da == db) continue;
        const double u = da / (da - db);
        const glm::dvec3 p = lerp(pa, pb, u);
        const double depth = scene_.string_height_mm(p.y) + pad - p.z;
        if (depth < 0) continue;  // passed above the string
        static constexpr char kNames[4] = {'p', 'i', 'm', 'a'};
        out.items[static_cast<std::size_t>(out.count++)] = {string, kNames[f], ta + (tb - ta) * u, depth};
      }
    }
  }
  std::sort(out.items.begin(), out.items.begin() + out.count,
            [](const Crossing& x, const Crossing& y) { return x.time_s < y.time_s; });
  return out;
}

}  // namespace gtr::ik
