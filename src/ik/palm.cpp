// The palm planner (see motion.h, "The palm"): at each onset a static arm solve finds where each
// hand's wrist must be for the fingers playing it to reach, and the palm then moves between those
// placements on minimum-jerk paths. Run by Motion::Motion after the shifts, presses and strokes;
// it reads them through the motion's own queries (where the hand is, what a finger aims at), so it
// is a friend of Motion rather than a free function.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <utility>

#include "motion_schedule.h"
#include "solve_memo.h"

namespace gtr::ik {

namespace {

// Where an onset wants a hand's palm, and by when.
struct PalmWant {
  double onset, arrive_by;
  glm::dvec3 offset;  // fretboard frame
  glm::dvec2 turn;    // palm turn (deg) about the board normal and the neck axis
};

// The fret targets of the event at onset t (they are sorted by onset).
std::pair<std::vector<Motion::FretTarget>::iterator, std::vector<Motion::FretTarget>::iterator> targets_at(
    std::vector<Motion::FretTarget>& targets, double t) {
  auto first = std::lower_bound(targets.begin(), targets.end(), t - 1e-6,
                                [](const Motion::FretTarget& a, double v) { return a.onset_s < v; });
  auto last = first;
  while (last != targets.end() && last->onset_s <= t + 1e-6) ++last;
  return {first, last};
}

std::size_t u(int i) { return static_cast<std::size_t>(i); }

}  // namespace

class PalmPlanner {
 public:
  explicit PalmPlanner(Motion& m) : m_(m), o_(m.options_), s_(*m.s_) {
    // Each plucking finger's strokes by onset (strokes are sorted by start, which a strum's spread
    // can reorder): one binary search per onset instead of a scan over every stroke.
    for (std::size_t f = 0; f < 4; ++f) {
      strokes_by_onset_[f].resize(s_.strokes[f].size());
      for (std::size_t k = 0; k < s_.strokes[f].size(); ++k) strokes_by_onset_[f][k] = k;
      std::stable_sort(strokes_by_onset_[f].begin(), strokes_by_onset_[f].end(),
                       [&](std::size_t a, std::size_t b) { return s_.strokes[f][a].onset < s_.strokes[f][b].onset; });
    }
  }

  void run(const std::vector<double>& onsets) {
    for (const double t : onsets) {
      place_fretting(t);
      place_plucking(t);
    }
    for (int s = 0; s < 2; ++s) schedule_moves(static_cast<Side>(s));
  }

 private:
  // The last fretting placement made for the notes just after its onset too (see palm_group_s).
  struct Group {
    bool valid = false;
    double t = 0.0, fret = 0.0, blend = 0.0;
    std::array<bool, kFingers> placed{};  // fingers whose notes the placement covers
    std::array<double, kFingers> miss_mm{};
    bool clamped = false;
    PalmWant want{};
  };
  // The last plucking placement made for strokes just after its onset too.
  struct PluckGroup {
    bool valid = false;
    double t = 0.0;
    std::array<bool, 4> placed{};  // plucking fingers whose next stroke the placement covers
  };
  // The fingers a fretting placement is for: pressing at this onset, or very soon after it.
  struct NewFingers {
    std::array<bool, kFingers> is_new{}, soon_included{};
    bool any = false;
  };

  // Fretting hand: the fingers pressing a note of this onset must reach; held notes if they can.
  void place_fretting(double t) {
    double fret, blend;
    m_.hand_at(t, fret, blend);
    if (follows_group(t, fret, blend)) return;
    group_.valid = false;
    const HandFrame h = m_.scene_.fretting_hand(fret, blend);
    // The hand where the schedule puts it, the palm free to move (no planned correction yet).
    ArmIkJob job = m_.arm_job(Side::kLeft, h.rotation, h.wrist, o_.palm_plan_iterations);
    job.pose = &pose_;
    const NewFingers nf = aim_fretting_fingers(t, fret, job);
    if (!nf.any) return;
    ArmSolve r;
    const glm::dvec2 turn = memo_solve_fretting(job, h, nf.is_new, r);
    wants_[0].push_back({t, t - o_.press_lead_s, to_board() * (r.wrist_target_world.mm - h.wrist.mm), turn});
    if (std::find(nf.soon_included.begin(), nf.soon_included.end(), true) != nf.soon_included.end()) {
      group_.valid = true;
      group_.t = t, group_.fret = fret, group_.blend = blend;
      group_.placed = nf.is_new;
      for (int f = 1; f < kFingers; ++f) group_.miss_mm[u(f)] = r.fingers[u(f)].distance_mm;
      group_.clamped = r.wrist_error_mm > 1.0;
      group_.want = wants_[0].back();
    }
    // What the settled hand could reach, for the fret targets of this onset (miss causes).
    for (auto [ft, end] = targets_at(m_.fret_targets_, t); ft != end; ++ft) {
      ft->settled_miss_mm = r.fingers[u(ft->finger)].distance_mm;
      ft->arm_clamped = r.wrist_error_mm > 1.0;
    }
  }

  // An onset whose notes the palm was already placed for, so soon after that onset that no palm
  // move fits between them: the palm stays where that placement put it.
  bool follows_group(double t, double fret, double blend) {
    if (!group_.valid || t - group_.t > o_.palm_group_s + 1e-9 || std::abs(fret - group_.fret) >= 1e-9 ||
        std::abs(blend - group_.blend) >= 1e-9)
      return false;
    const auto [first, last] = targets_at(m_.fret_targets_, t);
    bool covered = true;
    for (auto k = first; k != last; ++k) covered &= group_.placed[u(k->finger)];
    if (!covered || first == last) return false;
    wants_[0].push_back({t, t - o_.press_lead_s, group_.want.offset, group_.want.turn});
    for (auto ft = first; ft != last; ++ft) {
      ft->settled_miss_mm = group_.miss_mm[u(ft->finger)];
      ft->arm_clamped = group_.clamped;
    }
    return true;
  }

  // Each fretting finger's target in `job` for the placement at t: a finger with a note now
  // presses (a barre with barre_weight), one still holding an earlier note counts with
  // held_weight, one with a note very soon after (a grace note, a rolled chord, an arpeggio at
  // speed: no palm move fits between) is placed for it now; the others hover.
  NewFingers aim_fretting_fingers(double t, double fret, ArmIkJob& job) const {
    NewFingers nf;
    // The fingers with a note at this onset (a press held on through repeated notes has several).
    std::array<bool, kFingers> sounds_now{};
    for (auto [ft, end] = targets_at(m_.fret_targets_, t); ft != end; ++ft) sounds_now[u(ft->finger)] = true;
    for (int f = 1; f < kFingers; ++f) {
      FingerTarget ft = m_.fretting_target(f, t, fret);
      const auto& list = s_.presses[u(f)];
      auto it =
          std::upper_bound(list.begin(), list.end(), t, [](double v, const Press& p) { return v < p.press_start; });
      const Press* cur = it == list.begin() ? nullptr : &*(it - 1);
      ft.weight = 0.0;
      if (ft.goal == FingerGoal::kPress && cur && t < cur->release_start) {
        // A barre holds several strings: when not every finger can be had, it keeps the palm.
        if (sounds_now[u(f)])
          ft.weight = cur->barre ? o_.barre_weight : 1.0, nf.is_new[u(f)] = nf.any = true;
        else if (cur->onset < t)
          ft.weight = o_.held_weight;
      }
      if (ft.weight <= 0.0 && ft.goal == FingerGoal::kPress) ft.goal = FingerGoal::kHover;
      const Press* next = it == list.end() ? nullptr : &*it;
      const Press* soon = nullptr;
      if (cur && cur->onset > t + 1e-6 && cur->onset <= t + o_.palm_group_s)
        soon = cur;
      else if (next && (!cur || t >= cur->release_start) && next->onset <= t + o_.palm_group_s)
        soon = next;
      if (!nf.is_new[u(f)] && soon) {
        ft.goal = FingerGoal::kPress;
        ft.tip_world = m_.scene_.to_world(m_.pad_point(*soon));
        ft.flat = soon->barre;
        ft.line_dir_world =
            soon->barre ? m_.scene_.world_from_fretboard().linear * glm::dvec3(-1.0, 0.0, 0.0) : glm::dvec3(0.0);
        ft.weight = soon->barre ? o_.barre_weight : 1.0;
        nf.is_new[u(f)] = nf.soon_included[u(f)] = true;
      }
      ft.fixed_plane = false;  // a settled hand: every finger in the plane through its target
      job.fingers[u(f)] = ft;
    }
    return nf;
  }

  // solve_fretting, or what it gave for the same inputs before (o_.solve_memo). Its working pose
  // is not read after (every solve writes the joints it reads), so the memo need not keep it.
  glm::dvec2 memo_solve_fretting(ArmIkJob& job, const HandFrame& h, const std::array<bool, kFingers>& is_new,
                                 ArmSolve& r) const {
    SolveMemo* memo = o_.solve_memo.get();
    job.memo = nullptr;  // the placement is remembered whole, not its palm-turn search's trials
    if (!memo) return solve_fretting(job, h, is_new, r);
    MemoKey<SolveMemo::Impl::kPlacementWords> key;
    add_job(key, job);
    key.add(h.rotation);
    std::uint64_t news = 0;
    for (int f = 0; f < kFingers; ++f) news |= static_cast<std::uint64_t>(is_new[u(f)]) << f;
    key.word(news);
    key.add(m_.scene_.world_from_fretboard().linear);
    key.add(o_.palm_turn_max_deg);
    auto& placements = memo->impl().placements;
    if (const auto hit = placements.find(key)) {
      r = hit->solve;
      return hit->turn;
    }
    const glm::dvec2 turn = solve_fretting(job, h, is_new, r);
    placements.put(key, {turn, r});
    return turn;
  }

  // Solves the placement into `r`; returns the palm turn it needs (0 when the fingers reach
  // without one). The new notes come first: held fingers lift if they must.
  glm::dvec2 solve_fretting(ArmIkJob& job, const HandFrame& h, const std::array<bool, kFingers>& is_new,
                            ArmSolve& r) const {
    job.result = &r;
    job.Run();
    bool new_missed = false;
    for (int f = 1; f < kFingers; ++f)
      new_missed |= is_new[u(f)] && r.fingers[u(f)].distance_mm > job.reach_tolerance_mm;
    if (new_missed) {
      for (int f = 1; f < kFingers; ++f) {
        FingerTarget& ft = job.fingers[u(f)];
        if (!is_new[u(f)] && ft.goal == FingerGoal::kPress) ft.weight = 0.0, ft.goal = FingerGoal::kHover;
      }
      job.wrist_world = r.wrist_target_world;
      job.Run();
    }
    return search_palm_turn(job, h, is_new, r);
  }

  // Still short: let the palm turn too (about the board's normal and along the neck: the forearm's
  // pronation/supination and the wrist's deviation), within the limits solve_arm clamps to; keep
  // the turn that brings the farthest new finger closest. A turn's score: first how many of the
  // new fingers miss, then by how much in all (a barre's line counts).
  glm::dvec2 search_palm_turn(ArmIkJob& job, const HandFrame& h, const std::array<bool, kFingers>& is_new,
                              ArmSolve& r) const {
    auto miss_of = [&](const ArmSolve& a, int f) {
      return std::max(a.fingers[u(f)].distance_mm, a.fingers[u(f)].line_miss_mm);
    };
    auto worst_new = [&](const ArmSolve& a) {
      double w = 0.0;
      for (int f = 1; f < kFingers; ++f)
        if (is_new[u(f)]) w = std::max(w, miss_of(a, f));
      return w;
    };
    auto score = [&](const ArmSolve& a) {
      double sc = 0.0;
      for (int f = 1; f < kFingers; ++f)
        if (is_new[u(f)]) sc += miss_of(a, f) + (miss_of(a, f) > job.reach_tolerance_mm ? 1000.0 : 0.0);
      return sc;
    };
    glm::dvec2 turn(0.0);
    if (worst_new(r) <= job.reach_tolerance_mm || o_.palm_turn_max_deg <= 0.0) return turn;
    bool barre = false;
    for (int f = 1; f < kFingers; ++f) barre |= is_new[u(f)] && job.fingers[u(f)].flat;
    const WorldPoint wrist0 = job.wrist_world;
    // Worth turning for when one more finger reaches, or when it gains half a millimetre.
    double best = score(r);
    auto better = [&](double sc) { return sc < best - 0.5; };
    ArmSolve trial;
    const double a = o_.palm_turn_max_deg;
    std::array<glm::dvec2, 49> cands{};
    std::size_t n_cands = 0;
    if (barre) {  // a barre wants the knuckle line turned against the neck: search both turns together
      for (int i = -3; i <= 3; ++i)
        for (int k = -3; k <= 3; ++k) cands[n_cands++] = glm::dvec2(a * i / 3.0, a * k / 3.0);
    } else {
      for (const glm::dvec2 c :
           {glm::dvec2(a, 0), glm::dvec2(-a, 0), glm::dvec2(0, a), glm::dvec2(0, -a), glm::dvec2(0.5 * a, 0),
            glm::dvec2(-0.5 * a, 0), glm::dvec2(0, 0.5 * a), glm::dvec2(0, -0.5 * a)})
        cands[n_cands++] = c;
    }
    for (std::size_t c = 0; c < n_cands; ++c) {
      if (glm::length(cands[c]) == 0.0) continue;
      job.hand_rotation_world = m_.palm_turn_world(cands[c]) * h.rotation;
      job.wrist_world = wrist0;
      job.result = &trial;
      job.Run();
      if (better(score(trial))) best = score(trial), turn = cands[c], r = trial;
    }
    job.result = &r;
    return turn;
  }

  // This plucking finger's strokes of onsets in [from, to], as a range of strokes_by_onset_[f].
  std::pair<std::vector<std::size_t>::const_iterator, std::vector<std::size_t>::const_iterator> strokes_in(
      int f, double from, double to) const {
    const auto& list = s_.strokes[u(f)];
    const auto& idx = strokes_by_onset_[u(f)];
    auto k0 = std::lower_bound(idx.begin(), idx.end(), from - 1e-6,
                               [&](std::size_t a, double v) { return list[a].onset < v; });
    auto k1 = k0;
    while (k1 != idx.end() && list[*k1].onset < to + 1e-6) ++k1;
    return {k0, k1};
  }

  // Plucking hand: every finger stroking at this onset must cross its string.
  void place_plucking(double t) {
    bool covered = pluck_group_.valid && t - pluck_group_.t <= o_.palm_group_s + 1e-9;
    for (int f = 0; f < 4; ++f) {
      const auto [k0, k1] = strokes_in(f, t, t);
      if (k0 != k1) covered &= pluck_group_.placed[u(f)];
    }
    // Strokes the palm was already placed for with an earlier onset, too soon after it for a move.
    if (covered) return;
    pluck_group_.valid = false;
    const HandFrame& hand = s_.plucking_hand;
    ArmIkJob job = m_.arm_job(Side::kRight, hand.rotation, hand.wrist, o_.palm_plan_iterations);
    job.pose = &pose_;
    double first_start = t;
    bool any = false, any_soon = false;
    std::array<bool, 4> placed{};
    for (int f = 0; f < 4; ++f) {
      FingerTarget ft = m_.plucking_target(f, t);
      ft.weight = 0.0;
      const auto& list = s_.strokes[u(f)];
      // Its strokes of this onset; a finger with none here is placed for its first stroke within
      // palm_group_s (a bass and a treble note a few ms apart: no palm move fits between them).
      auto [k0, k1] = strokes_in(f, t, t);
      if (k0 == k1) {
        std::tie(k0, k1) = strokes_in(f, t, t + o_.palm_group_s);
        if (k0 != k1) k1 = k0 + 1, any_soon = true;
      }
      for (auto k = k0; k != k1; ++k) {
        const Stroke& st = list[*k];
        // Halfway between the stroke's start (its outermost point) and its first crossing.
        ft.goal = FingerGoal::kPress;
        const double x_cross = m_.board_->string_x_mm(st.strings[0], st.y);
        ft.tip_world = m_.scene_.to_world(FretboardPoint(0.5 * (st.x0 + x_cross), st.y, st.z));
        ft.weight = 1.0;
        any = placed[u(f)] = true;
        first_start = std::min(first_start, st.start);
      }
      if (ft.weight <= 0.0 && ft.goal == FingerGoal::kPress) ft.goal = FingerGoal::kHover;
      job.fingers[u(f)] = ft;
    }
    if (any_soon) pluck_group_ = {true, t, placed};
    if (!any) return;
    ArmSolve r;
    job.result = &r;
    job.Run();
    wants_[1].push_back(
        {t, first_start - 0.005, to_board() * (r.wrist_target_world.mm - hand.wrist.mm), glm::dvec2(0.0)});
  }

  // Minimum-jerk moves between one hand's planned placements, as fast as needed but no faster than
  // allowed.
  void schedule_moves(Side side) {
    const std::size_t s = u(static_cast<int>(side));
    auto& keys = s_.palm[s];
    glm::dvec3 prev(0.0);
    glm::dvec2 prev_turn(0.0);
    double prev_onset = -1e9, last_end = -1e9;
    // The turn is bounded by the wrist's speed as the blend is (70 % of its top speed).
    const double wrist_speed = m_.skeleton_.joint(joint_index(Side::kLeft, kWrist)).max_speed_rad_s;
    auto duration = [&](double d, const glm::dvec2& dturn) {
      return std::max(o_.limits.palm_move_s(d),
                      kMinJerkPeakSpeed * glm::length(dturn) * std::numbers::pi / 180.0 / (0.7 * wrist_speed));
    };
    for (const PalmWant& w : wants_[s]) {
      if (glm::length(w.offset - prev) > 1e-6 || glm::length(w.turn - prev_turn) > 1e-6) {
        const double earliest = std::max(prev_onset + 0.005, keys.empty() ? -1e9 : keys.back().t0 + 1e-6);
        // Unhurried when there is time: over the whole gap since the last onset, up to palm_move_max_s
        // (a palm moving at its top speed drags the fingers held on it, and those reaching from it,
        // faster than fingers turn).
        auto unhurried = [&](double d, const glm::dvec2& dturn) {
          return std::max(duration(d, dturn), std::min(o_.palm_move_max_s, w.arrive_by - earliest));
        };
        double start = std::max(w.arrive_by - unhurried(glm::length(w.offset - prev), w.turn - prev_turn), earliest);
        // Still moving toward the previous offset (late): change course from where the palm is.
        glm::dvec3 from = prev;
        glm::dvec2 from_turn = prev_turn;
        auto where = [&](double at) {
          if (at < last_end) from = m_.palm_offset(side, at).v, from_turn = m_.palm_turn_deg(side, at);
        };
        where(start);
        start = std::max(w.arrive_by - unhurried(glm::length(w.offset - from), w.turn - from_turn), earliest);
        where(start);
        const double arrive = std::max(
            w.arrive_by, start + duration(glm::length(w.offset - from), w.turn - from_turn));  // late when held back
        keys.add({start, arrive, {from, from_turn}, {w.offset, w.turn}});
        prev = w.offset;
        prev_turn = w.turn;
        last_end = arrive;
      }
      prev_onset = w.onset;
      if (side == Side::kLeft)  // the fretting palm is where this event wants it from `last_end` on
        for (auto [ft, end] = targets_at(m_.fret_targets_, w.onset); ft != end; ++ft) ft->palm_arrival_s = last_end;
    }
  }

  glm::dmat3 to_board() const { return glm::transpose(m_.scene_.world_from_fretboard().linear); }

  Motion& m_;
  const MotionOptions& o_;
  MotionSchedule& s_;
  std::array<std::vector<PalmWant>, 2> wants_;
  Pose pose_;  // the solves' working pose, carried from onset to onset as the original loop did
  std::array<std::vector<std::size_t>, 4> strokes_by_onset_;
  Group group_;
  PluckGroup pluck_group_;
};

void plan_palm(Motion& motion, const std::vector<double>& onsets) { PalmPlanner(motion).run(onsets); }

}  // namespace gtr::ik
