// Rehearsal by passage, shared by perform::rehearse (the whole piece) and perform::PerformanceStream
// (a window at a time). Private to src/perform.
#pragma once

#include <algorithm>
#include <cstddef>
#include <limits>
#include <memory>
#include <set>
#include <tuple>
#include <vector>

#include "gtr/core/run_tasks.h"
#include "gtr/fingering/planner.h"
#include "gtr/perform/rehearse.h"

namespace gtr::perform::detail {

// failed_fingerings over the notes [lo, hi) only.
std::vector<fingering::AvoidedFingering> failed_fingerings_in(const Score& score, const fingering::Plan& plan,
                                                              const Performance& performance, double chord_tolerance_s,
                                                              std::size_t lo, std::size_t hi);

inline bool same_way(const fingering::NoteFingering& a, const fingering::NoteFingering& b) {
  return a.string == b.string && a.fret == b.fret && a.finger == b.finger && a.hand_position == b.hand_position &&
         a.barre == b.barre;
}
inline bool missed(const NoteOutcome& o) { return o.status != NoteStatus::kHit && o.status != NoteStatus::kLate; }

// Passage sizes, in note events (chords). The re-plan starts this many events before the first miss
// (more than the window's look-ahead: its choices there come from a history of their own, so it is
// spliced in only from where it agrees with the previous take) and reads at least this many past
// the last (more until it agrees with the previous take again).
constexpr std::size_t kPlanBefore = 10;
constexpr std::size_t kPlanAfter = 10;
constexpr std::size_t kPlanAfterMax = 40;
// The hands play a passage from at least this many events (and this long) before what changed, so
// their state where it begins is the piece's rather than a standing start, and are judged on a few
// events past it (a new fingering may leave the hand too late for the old notes after it).
constexpr std::size_t kWarmUpEvents = 6;
constexpr double kWarmUpS = 1.5;
constexpr std::size_t kJudgeAfter = 4;
// Misses whose re-plans would overlap are one passage.
constexpr std::size_t kJoinGap = kPlanBefore + kPlanAfter;

// The piece's events (chords: onsets within the chord tolerance) as contiguous note ranges.
struct Events {
  std::vector<std::size_t> first;    // first note of each event, then the note count
  std::vector<std::size_t> of_note;  // the event of each note
  std::size_t size() const { return first.size() - 1; }
};
inline Events events_of(const Score& score, double chord_tolerance_s) {
  Events e;
  e.of_note.resize(score.notes.size());
  for (const auto& ev : fingering::group_events(score, chord_tolerance_s)) {
    e.first.push_back(ev.front());
    for (std::size_t i : ev) e.of_note[i] = e.first.size() - 1;
  }
  e.first.push_back(score.notes.size());
  return e;
}

// The notes of events [e0, e1), at their times in the piece.
inline Score passage_score(const Score& score, const Events& ev, std::size_t e0, std::size_t e1) {
  Score s;
  s.title = score.title;
  s.tempo = score.tempo;
  s.time_signature = score.time_signature;
  s.notes.assign(score.notes.begin() + static_cast<std::ptrdiff_t>(ev.first[e0]),
                 score.notes.begin() + static_cast<std::ptrdiff_t>(ev.first[e1]));
  update_length(s);
  return s;
}
inline fingering::Plan passage_plan(const fingering::Plan& plan, const Events& ev, std::size_t e0, std::size_t e1) {
  fingering::Plan p;
  p.method = plan.method;
  p.notes.assign(plan.notes.begin() + static_cast<std::ptrdiff_t>(ev.first[e0]),
                 plan.notes.begin() + static_cast<std::ptrdiff_t>(ev.first[e1]));
  return p;
}

// The Motions of a stream or of a whole-piece rehearsal are all of one body, board and options:
// they share their solves (a passage rehearsed is played again and again, its take and the
// alternative share most of their hands; the same Motions, sooner: a third of the first window's
// time on avrv356p's barres).
inline ik::MotionOptions with_solve_memo(ik::MotionOptions o) {
  o.solve_memo = std::make_shared<ik::SolveMemo>();
  return o;
}

// Rehearsal by passage: a miss re-plans the events around it, not the piece, so a round costs what
// its misses need, whatever the piece's length.
class PassageRehearsal {
 public:
  PassageRehearsal(const Score& score, const Fretboard& board, fingering::Method method,
                   const fingering::HandrixOptions& options, const ik::Anthropometry& body,
                   const PerformOptions& perform_options, const ik::MotionOptions& motion_options)
      : score_(score),
        board_(board),
        method_(method),
        options_(options),
        body_(body),
        perform_options_(perform_options),
        motion_options_(motion_options),
        ev_(events_of(score, options.chord_tolerance_s)) {
    for (const fingering::AvoidedFingering& a : options_.avoid) known_.insert(key(a));
  }

  const Events& events() const { return ev_; }
  // How a passage's two takes are played (StreamOptions::run_takes; empty: one after the other).
  void run_takes_with(RunTasks runner) { run_takes_ = std::move(runner); }
  // Hands too slow for a shift the plan thought it could make: the re-plans price lack of time as
  // these hands need it (HandModel::rehearsal_too_fast_cost).
  void price_time_as_the_hands_need_it() {
    fingering::HandModel& h = options_.hand;
    h.too_fast_cost = std::max(h.too_fast_cost, h.rehearsal_too_fast_cost);
    h.too_fast_cost_per_s = std::max(h.too_fast_cost_per_s, h.rehearsal_too_fast_cost_per_s);
  }

  struct Rounds {
    int played = 0;     // rounds with something new to try
    int last_kept = 0;  // the last round a passage was kept in (0: none)
  };
  // Up to `rounds` rounds over the misses among notes [lo, hi) of `judged` (and the misses of the ways
  // tried for them): the misses close together one passage, spliced from event `min_event` on.
  // Each way is tried once: what was avoided is remembered across calls.
  Rounds run_rounds(int rounds, std::size_t lo, std::size_t hi, std::size_t min_event, fingering::Plan& plan,
                    Performance& judged, Rehearsal& account) {
    forget_before(min_event);
    Rounds r;
    std::vector<fingering::AvoidedFingering> tried_failed;  // what the passages' new ways missed
    for (int round = 1; round <= rounds; ++round) {
      std::vector<fingering::AvoidedFingering> candidates =
          failed_fingerings_in(score_, plan, judged, options_.chord_tolerance_s, lo, hi);
      candidates.insert(candidates.end(), tried_failed.begin(), tried_failed.end());
      tried_failed.clear();
      std::vector<std::size_t> new_events;
      for (const fingering::AvoidedFingering& a : candidates)
        if (ev_.of_note[a.note] >= min_event && known_.insert(key(a)).second) {
          options_.avoid.push_back(a);
          new_events.push_back(ev_.of_note[a.note]);
        }
      if (new_events.empty()) break;  // nothing new to try: another round would play the same plan
      r.played = round;
      std::sort(new_events.begin(), new_events.end());
      bool kept = false;
      for (std::size_t k = 0; k < new_events.size();) {
        std::size_t m1 = new_events[k], j = k + 1;
        while (j < new_events.size() && new_events[j] <= m1 + kJoinGap) m1 = new_events[j++];
        kept = try_passage(new_events[k], m1, min_event, plan, judged.notes, account, tried_failed) || kept;
        k = j;
      }
      if (kept) r.last_kept = round;
    }
    return r;
  }

  // The passage around the misses of events [m0, m1]: re-planned with every avoided way priced,
  // spliced into `plan` from the last event before the misses where both agree to the first after
  // them where they agree again, and played by the hands both ways from the same warm-up. Kept when
  // the hands miss fewer of its notes (and of the few after it) than with `plan`; `outcomes`
  // (parallel to the score's notes) then takes what they did. True when kept.
  bool try_passage(std::size_t m0, std::size_t m1, std::size_t min_event, fingering::Plan& plan,
                   std::vector<NoteOutcome>& outcomes, Rehearsal& account,
                   std::vector<fingering::AvoidedFingering>& tried_failed) const {
    const std::size_t E = ev_.size();
    const std::size_t p0 = m0 > kPlanBefore ? m0 - kPlanBefore : 0;
    fingering::Plan replanned;
    std::size_t a = p0, b = p0;
    for (std::size_t after = kPlanAfter;; after *= 2) {
      const std::size_t p1 = std::min(E, m1 + 1 + after);
      replanned = replan(p0, p1);
      auto alike = [&](std::size_t e) {
        for (std::size_t i = ev_.first[e]; i < ev_.first[e + 1]; ++i)
          if (!same_way(plan.notes[i], replanned.notes[i - ev_.first[p0]])) return false;
        return true;
      };
      a = p0;
      for (std::size_t e = m0; e-- > p0;)
        if (alike(e)) {
          a = e + 1;
          break;
        }
      b = p1;
      for (std::size_t e = m1 + 1; e < p1; ++e)
        if (alike(e)) {
          b = e;
          break;
        }
      // Else still different at its end: read further, up to kPlanAfterMax (a re-plan priced
      // otherwise throughout, as with the rehearsal's price of time, may never agree again).
      if (b < p1 || p1 == E || after >= kPlanAfterMax) break;
    }
    a = std::max(a, min_event);  // what was played already stays as it was
    bool differs = false;
    for (std::size_t i = ev_.first[a]; i < ev_.first[b] && !differs; ++i)
      differs = !same_way(plan.notes[i], replanned.notes[i - ev_.first[p0]]);
    if (!differs) return false;  // the re-plan plays the passage as before

    std::size_t q0 = a;
    while (q0 > 0 && (a - q0 < kWarmUpEvents ||
                      score_.notes[ev_.first[a]].onset_s - score_.notes[ev_.first[q0]].onset_s < kWarmUpS))
      --q0;
    const std::size_t judge_end = std::min(E, b + kJudgeAfter);
    const std::size_t q1 = std::min(E, judge_end + kJudgeAfter);
    const Score passage = passage_score(score_, ev_, q0, q1);
    fingering::Plan before = passage_plan(plan, ev_, q0, q1);
    fingering::assign_right_hand(passage, before, options_.chord_tolerance_s);  // both from the same standing start
    fingering::Plan after = before;
    const std::size_t base = ev_.first[q0];
    for (std::size_t i = ev_.first[a]; i < ev_.first[b]; ++i)
      after.notes[i - base] = replanned.notes[i - ev_.first[p0]];
    fingering::assign_right_hand(passage, after, options_.chord_tolerance_s);
    // The two takes are independent (each its own Motion of const inputs): run_takes_ may play them
    // side by side (StreamOptions::run_takes).
    Performance old_take, new_take;
    run_tasks(run_takes_, 2,
              [&](std::size_t k) { (k == 0 ? old_take : new_take) = play(passage, k == 0 ? before : after); });
    ++account.passages_tried;
    account.passage_notes += 2 * passage.notes.size();
    const std::size_t j0 = ev_.first[a] - base, j1 = ev_.first[judge_end] - base;
    // What the new way missed is worth avoiding next round, kept or not (as a player tries a third
    // way after a second that failed too).
    for (const fingering::AvoidedFingering& f : failed_fingerings(passage, after, new_take, options_.chord_tolerance_s))
      if (f.note >= j0 && f.note < j1) tried_failed.push_back({f.note + base, f.string, f.fret, f.finger});
    // The passage in stretches where the two plans differ, each taken from the way whose hands
    // missed fewer of its notes (and of the few events after it).
    auto misses = [&](const Performance& p, std::size_t e0, std::size_t e1) {
      int n = 0;
      for (std::size_t i = ev_.first[e0]; i < ev_.first[e1]; ++i) n += missed(p.notes[i - base]);
      return n;
    };
    auto differs_at = [&](std::size_t e) {
      for (std::size_t i = ev_.first[e]; i < ev_.first[e + 1]; ++i)
        if (!same_way(before.notes[i - base], after.notes[i - base])) return true;
      return false;
    };
    fingering::Plan mixed = before;
    std::size_t taken = 0, stretches = 0;
    for (std::size_t e = a; e < b;) {
      if (!differs_at(e)) {
        ++e;
        continue;
      }
      std::size_t end = e;
      while (end < b && differs_at(end)) ++end;
      const std::size_t judged_to = std::min(E, end + kJudgeAfter);
      ++stretches;
      if (misses(new_take, e, judged_to) < misses(old_take, e, judged_to)) {
        ++taken;
        for (std::size_t i = ev_.first[e]; i < ev_.first[end]; ++i) mixed.notes[i - base] = after.notes[i - base];
      }
      e = end;
    }
    if (taken == 0) return false;
    Performance mixed_take;
    const Performance* kept = &new_take;
    if (taken < stretches) {
      fingering::assign_right_hand(passage, mixed, options_.chord_tolerance_s);
      mixed_take = play(passage, mixed);
      account.passage_notes += passage.notes.size();
      kept = &mixed_take;
    } else {
      mixed = after;
    }
    int old_misses = 0, new_misses = 0;
    for (std::size_t j = j0; j < j1; ++j) old_misses += missed(old_take.notes[j]), new_misses += missed(kept->notes[j]);
    if (new_misses >= old_misses) return false;
    for (std::size_t i = ev_.first[a]; i < ev_.first[b]; ++i) plan.notes[i] = mixed.notes[i - base];
    for (std::size_t j = j0; j < j1; ++j) outcomes[base + j] = kept->notes[j];
    ++account.passages_kept;
    return true;
  }

 private:
  Performance play(const Score& passage, const fingering::Plan& plan) const {
    const ik::Motion motion(passage, plan, board_, body_, motion_options_);
    return perform(passage, plan, motion, board_, perform_options_);
  }
  // Forgets the avoided ways no passage from `min_event` on can read (a passage re-plans from
  // kPlanBefore events before its misses, and the stream's min_event only grows), so the list and
  // its copy per re-plan follow the window, not the piece's misses so far. The same plans.
  void forget_before(std::size_t min_event) {
    if (min_event <= kPlanBefore) return;
    const std::size_t first = ev_.first[min_event - kPlanBefore];
    std::erase_if(options_.avoid, [&](const fingering::AvoidedFingering& a) { return a.note < first; });
    known_.erase(known_.begin(),
                 known_.lower_bound(Key(first, std::numeric_limits<int>::min(), std::numeric_limits<int>::min(),
                                        std::numeric_limits<int>::min())));
  }
  // The optimiser's plan of events [e0, e1) alone, with the avoided ways among its notes.
  fingering::Plan replan(std::size_t e0, std::size_t e1) const {
    const Score passage = passage_score(score_, ev_, e0, e1);
    fingering::HandrixOptions o = options_;
    o.avoid.clear();
    o.finger_pass.enabled = o.finger_pass.enabled && o.finger_pass.in_rehearsal;
    // Every way to each option, not the window's beam of the few cheapest: the way around a miss
    // (a shift made events earlier, as time is priced here) is seldom among them where it starts.
    o.window_beam = std::numeric_limits<int>::max();
    const std::size_t lo = ev_.first[e0], hi = ev_.first[e1];
    for (const fingering::AvoidedFingering& x : options_.avoid)
      if (x.note >= lo && x.note < hi) o.avoid.push_back({x.note - lo, x.string, x.fret, x.finger});
    return fingering::plan_with(method_, passage, board_, o);
  }

  const Score& score_;
  const Fretboard& board_;
  fingering::Method method_;
  fingering::HandrixOptions options_;
  const ik::Anthropometry& body_;
  const PerformOptions& perform_options_;
  const ik::MotionOptions& motion_options_;
  Events ev_;
  // What was already avoided, by (note, string, fret, finger): a sorted set, not a scan per miss.
  using Key = std::tuple<std::size_t, int, int, int>;
  static Key key(const fingering::AvoidedFingering& a) { return Key(a.note, a.string, a.fret, a.finger); }
  std::set<Key> known_;
  RunTasks run_takes_;
};

}  // namespace gtr::perform::detail
