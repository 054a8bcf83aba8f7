// The joint moves (see JointMove in motion_schedule.h), planned last: run by Motion::Motion,
// reading the motion's own fingertip-target solve (Motion::pose_impl) as it plans.
//
// Where the fingertip-target solve turns a fretting finger's joint faster than kShare of its limit
// off the string (a fingertip stretched toward a point at the edge of its reach, near the straight
// finger where the PIP turns fastest for the least fingertip motion; a transit timed by fingertip
// distance whose joints turn far; a lift from a held note the palm dragged out of reach), that
// stretch is grown, within the time from the note's lift to the next press being down, until a
// minimum-jerk move in joint space between the solve's poses at its ends peaks at kPeak of every
// joint's limit (or the whole time is used), and the finger makes that move instead. The ends are
// the solve's own poses, so a press still lands exactly where and when the schedule has it; and
// nothing is made later: only the path between is changed.
#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <unordered_map>
#include <utility>
#include <vector>

#include "motion_schedule.h"

namespace gtr::ik {

namespace {

constexpr double kStep = 0.005;   // the solve sampled this often (finer than any frame rate shows)
constexpr double kShare = 0.9;    // faster than this share of a joint's limit: replaced
constexpr double kPeak = 0.8;     // the joint move's peak, share of each joint's limit, where time allows
constexpr double kAfter = 0.05;   // sampled: a lift and this long after it,
constexpr double kBefore = 0.12;  // and a press and this long before it (a transit's fast part)
constexpr double kDip = 1.0;      // a move's fingertip lower than the solve's by more than this (mm): a via
constexpr int kVias = 2;          // at most this deep

using Angles = std::array<double, 4>;  // MCP abduction, MCP flexion, PIP, DIP (rad)
using Moves = MinJerkTrack<Angles>;

std::size_t u(int i) { return static_cast<std::size_t>(i); }

}  // namespace

class JointMovePlanner {
 public:
  explicit JointMovePlanner(Motion& m) : m_(m) {}

  void run() {
    for (int finger = 1; finger < kFingers; ++finger) {
      for (int j = 0; j < 4; ++j)
        limit_[u(j)] = m_.skeleton_.joint(finger_joint(Side::kLeft, finger, j < 2 ? 0 : j - 1)).max_speed_rad_s;
      plan_finger(finger);
    }
  }

 private:
  // The stretches between one press being lifted (lo) and the next being down (hi); the first press
  // from kBefore before its press starts, the last one until kAfter after its lift ends.
  void plan_finger(int finger) {
    const auto& list = m_.s_->presses[u(finger)];
    Moves& moves = m_.s_->joint_moves[u(finger)];
    for (std::size_t k = 0; k <= list.size(); ++k) {
      if (list.empty()) break;
      const double lo = k == 0 ? list[0].press_start - kBefore : list[k - 1].release_start;
      // (A late press is still on its way down at its onset: the fingertip-target solve's press, which
      // is nearest the string there, is kept from the onset on.)
      const double hi =
          k == list.size() ? list[k - 1].release_end + kAfter : std::min(list[k].pressed_at, list[k].onset - 0.002);
      if (hi - lo < 1e-4) continue;
      // Sampled on the grid: the lift and after it, the transit's end and the press.
      const double lift_end = k == 0 ? lo : list[k - 1].release_end + kAfter;
      const double press_from = k == list.size() ? hi : list[k].press_start - kBefore;
      const double press_start = k == list.size() ? hi : list[k].press_start;
      std::vector<std::pair<double, double>> spans;
      if (press_from <= lift_end)
        spans.emplace_back(lo, hi);
      else
        spans = {{lo, lift_end}, {press_from, hi}};
      for (const auto& [s0, s1] : spans) replace_fast_samples(finger, s0, s1, lo, hi, lift_end, press_start, moves);
    }
  }

  // Each sample of [s0, s1] (the grid times inside and the ends) whose step turns a joint faster
  // than kShare of its limit becomes a joint move, grown around it within [lo, hi] until slow enough.
  void replace_fast_samples(int finger, double s0, double s1, double lo, double hi, double lift_end, double press_start,
                            Moves& moves) {
    std::vector<double> ts{s0};
    for (double g = std::floor(s0 / kStep) + 1; g * kStep < s1 - 1e-9; g += 1) ts.push_back(g * kStep);
    ts.push_back(s1);
    std::vector<Angles> qs(ts.size());
    for (std::size_t i = 0; i < ts.size(); ++i) qs[i] = angles(finger, ts[i]);
    for (std::size_t i = 1; i < ts.size(); ++i) {
      if (!moves.empty() && ts[i] <= moves.back().t1) continue;
      double r = 0.0;
      for (std::size_t q = 0; q < 4; ++q)
        r = std::max(r, std::abs(qs[i][q] - qs[i - 1][q]) / (ts[i] - ts[i - 1]) / limit_[q]);
      if (r <= kShare) continue;
      // Grow [a, b] around the fast sample until the joint move is slow enough.
      const double floor_t = moves.empty() ? lo : std::max(lo, moves.back().t1);
      double a = std::max(floor_t, ts[i - 1]), b = ts[i];
      Angles qa = angles(finger, a), qb = angles(finger, b);
      // Grown a grid step at a time either way: first over the time off the string (a joint-space
      // path during a lift or a press leaves the string aslant and may brush its neighbours),
      // then into the lift and the press if it must.
      const double air_lo = std::max(floor_t, std::min(a, lift_end - kAfter)),
                   air_hi = std::min(hi, std::max(b, press_start));
      for (const auto& [from, to] : {std::pair{air_lo, air_hi}, std::pair{floor_t, hi}})
        for (int grow = 0; grow < 200 && peak(qa, qb, b - a) > kPeak; ++grow) {
          const bool can_a = a > from + 1e-9, can_b = b < to - 1e-9;
          if (!can_a && !can_b) break;
          if (can_a) a = std::max(from, (std::ceil(a / kStep - 1e-9) - 1) * kStep), qa = angles(finger, a);
          if (can_b) b = std::min(to, (std::floor(b / kStep + 1e-9) + 1) * kStep), qb = angles(finger, b);
        }
      add_with_vias(finger, a, b, qa, qb, moves, 0);
    }
  }

  // A straight line in joint space can carry the fingertip lower over the strings than the
  // fingertip-target solve would (which keeps it at its hover height): where it dips more than kDip
  // below that (or below the hover height), the move passes through the solve's pose there instead
  // (two moves, within the limits), at most kVias deep.
  void add_with_vias(int finger, double a, double b, const Angles& qa, const Angles& qb, Moves& moves, int depth) {
    double worst = kDip, at = 0.0;
    if (depth < kVias)
      for (double g = std::floor(a / kStep) + 1; g * kStep < b - 1e-9; g += 1) {
        const double t = g * kStep, s = min_jerk((t - a) / (b - a));
        Angles q{};
        for (std::size_t k = 0; k < 4; ++k) q[k] = qa[k] + (qb[k] - qa[k]) * s;
        double solved = 0.0, on_line = 0.0;
        clearances(finger, t, q, solved, on_line);
        const double dip = std::min(m_.options_.hover_mm, solved) - on_line;
        if (dip > worst) worst = dip, at = t;
      }
    if (worst > kDip) {
      const Angles qm = angles(finger, at);
      if (peak(qa, qm, at - a) <= 1.0 && peak(qm, qb, b - at) <= 1.0) {
        add_with_vias(finger, a, at, qa, qm, moves, depth + 1);
        add_with_vias(finger, at, b, qm, qb, moves, depth + 1);
        return;
      }
    }
    moves.add({a, b, qa, qb});
  }

  // The solve's angles of `finger` at t: memoised on the kStep grid for every fretting finger (the
  // fingers of a chord lift and press together), solved afresh at any other time.
  Angles angles(int finger, double t) {
    const double g = std::round(t / kStep);
    const bool on_grid = std::abs(t - g * kStep) < 1e-12;
    if (!on_grid) {
      std::array<Angles, kFingers> all{};
      solve(t, all);
      return all[u(finger)];
    }
    auto [it, fresh] = memo_.try_emplace(static_cast<long long>(g));
    if (fresh) {
      solve(t, it->second.angles);
      it->second.t = t;
      it->second.pose = f_.pose;
    }
    return it->second.angles[u(finger)];
  }
  void solve(double t, std::array<Angles, kFingers>& all) {
    m_.pose_impl(t, f_, false, true, false);
    for (int h = 1; h < kFingers; ++h) {
      const auto& q0 = f_.pose.q[u(finger_joint(Side::kLeft, h, 0))];
      all[u(h)] = {q0[0], q0[1], f_.pose.q[u(finger_joint(Side::kLeft, h, 1))][0],
                   f_.pose.q[u(finger_joint(Side::kLeft, h, 2))][0]};
    }
  }

  // Pad clearance over the strings (mm) of `finger` at t as the solve poses it (`solved`), and with
  // its angles set to q instead (`with_q`; the rest of the hand as the solve has it there).
  void clearances(int finger, double t, const Angles& q, double& solved, double& with_q) {
    // The solve at a grid time angles() already made is its pose again (the solve's state is the
    // forward kinematics of its pose): the same numbers without a second arm and finger solve.
    const auto it = memo_.find(static_cast<long long>(std::round(t / kStep)));
    if (it != memo_.end() && std::bit_cast<std::uint64_t>(it->second.t) == std::bit_cast<std::uint64_t>(t)) {
      f_.pose = it->second.pose;
      m_.skeleton_.forward(f_.pose, f_.state);
    } else {
      m_.pose_impl(t, f_, false, true, false);
    }
    solved = pad_clearance(finger);
    f_.pose.q[u(finger_joint(Side::kLeft, finger, 0))] = {q[0], q[1], 0.0};
    f_.pose.q[u(finger_joint(Side::kLeft, finger, 1))] = {q[2], 0.0, 0.0};
    f_.pose.q[u(finger_joint(Side::kLeft, finger, 2))] = {q[3], 0.0, 0.0};
    m_.skeleton_.forward(f_.pose, f_.state);
    with_q = pad_clearance(finger);
  }
  double pad_clearance(int finger) const {
    const glm::dvec3 tip = m_.scene_.to_fretboard(WorldPoint(f_.state.tip_world_mm[0][u(finger)])).mm;
    return tip.z - m_.options_.fingertip_radius_mm - m_.scene_.string_height_mm(tip.y);
  }

  // Peak speed share of a joint-space minimum-jerk move from a to b over T (of the finger's limits).
  double peak(const Angles& a, const Angles& b, double T) const {
    double r = 0.0;
    for (std::size_t k = 0; k < 4; ++k)
      r = std::max(r, kMinJerkPeakSpeed * std::abs(b[k] - a[k]) / (std::max(1e-9, T) * limit_[k]));
    return r;
  }

  Motion& m_;
  MotionFrame f_;  // the solve's working frame
  // A grid time's solve: every fretting finger's angles and the pose, at the time it was solved at.
  struct Solved {
    double t = 0.0;
    std::array<Angles, kFingers> angles{};
    Pose pose;
  };
  std::unordered_map<long long, Solved> memo_;
  Angles limit_{};  // the finger being planned: each angle's speed limit
};

void plan_joint_moves(Motion& m) { JointMovePlanner(m).run(); }

}  // namespace gtr::ik
