#include "gtr/perform/rehearse.h"

#include <algorithm>
#include <optional>
#include <set>
#include <string>
#include <tuple>

#include "gtr/core/error.h"
#include "gtr/fingering/planner.h"

namespace gtr::perform {

std::vector<fingering::AvoidedFingering> failed_fingerings(const Score& score, const fingering::Plan& plan,
                                                           const Performance& performance, double chord_tolerance_s) {
  std::vector<fingering::AvoidedFingering> out;
  const std::size_t n = std::min({performance.notes.size(), plan.notes.size(), score.notes.size()});
  for (std::size_t i = 0; i < n; ++i) {
    const NoteOutcome& o = performance.notes[i];
    if (o.status == NoteStatus::kHit || o.status == NoteStatus::kLate) continue;
    // A stroke the plucking hand never made is not the fingering's doing, nor a note that shares
    // its string with another of its chord (a unison played once, a chord of more notes than strings).
    if (o.cause == MissCause::kNone || o.cause == MissCause::kNotPlucked || o.cause == MissCause::kUnison ||
        o.cause == MissCause::kSharedString)
      continue;
    const fingering::NoteFingering& f = plan.notes[i];
    out.push_back({i, f.string, f.fret, f.finger});
    // A shift too fast for the hands: the note it left from may be what to play another way (the
    // hand moving earlier, as the built-in piece's A3 at 19.05 s before its B7 chord in position VII).
    if (o.cause == MissCause::kTooFast) {
      const double t = score.notes[i].onset_s;
      for (std::size_t j = i; j-- > 0;) {
        if (score.notes[j].onset_s >= t - chord_tolerance_s) continue;
        const fingering::NoteFingering& b = plan.notes[j];
        if (b.fret == 0) continue;
        if (b.hand_position != f.hand_position) out.push_back({j, b.string, b.fret, b.finger});
        break;
      }
    }
    // An open string a barre of its own chord lay across (the index lies over every string from 1 to
    // the barre's last): the barre failed too, and playing the open string elsewhere is not the only
    // way out (dowland's Lachrimae at 6.67 s: fingers instead of a barre on strings 4-5).
    if (f.fret > 0 || o.cause != MissCause::kCollision) continue;
    // Its chord's notes are its neighbours in the score (in onset order).
    const double t = score.notes[i].onset_s;
    std::size_t lo = i, hi = i + 1;
    while (lo > 0 && score.notes[lo - 1].onset_s >= t - chord_tolerance_s) --lo;
    while (hi < n && score.notes[hi].onset_s <= t + chord_tolerance_s) ++hi;
    for (std::size_t j = lo; j < hi; ++j) {
      const fingering::NoteFingering& b = plan.notes[j];
      if (j != i && b.barre && b.fret > 0 && b.string > f.string) out.push_back({j, b.string, b.fret, b.finger});
    }
  }
  return out;
}

namespace {

bool same_way(const fingering::NoteFingering& a, const fingering::NoteFingering& b) {
  return a.string == b.string && a.fret == b.fret && a.finger == b.finger && a.hand_position == b.hand_position &&
         a.barre == b.barre;
}
bool missed(const Performance& p, std::size_t i) {
  return p.notes[i].status != NoteStatus::kHit && p.notes[i].status != NoteStatus::kLate;
}

// The two plans cut into passages at the events they play alike; each passage taken from the plan
// whose hands missed fewer of its notes. The right hand is assigned again over the whole. Empty
// when `b` wins no passage (or every one: then it is `b`).
std::optional<fingering::Plan> merge_passages(const Score& score, const fingering::Plan& a, const Performance& pa,
                                              const fingering::Plan& b, const Performance& pb, double chord_tolerance_s) {
  const auto events = fingering::group_events(score, chord_tolerance_s);
  fingering::Plan merged = a;
  std::size_t taken = 0, differing = 0;
  std::size_t e = 0;
  while (e < events.size()) {
    auto alike = [&](std::size_t ev) {
      return std::all_of(events[ev].begin(), events[ev].end(), [&](std::size_t i) { return same_way(a.notes[i], b.notes[i]); });
    };
    if (alike(e)) {
      ++e;
      continue;
    }
    std::size_t end = e;
    int miss_a = 0, miss_b = 0;
    while (end < events.size() && !alike(end)) {
      for (std::size_t i : events[end]) miss_a += missed(pa, i), miss_b += missed(pb, i);
      ++end;
    }
    ++differing;
    if (miss_b < miss_a) {
      ++taken;
      for (std::size_t ev = e; ev < end; ++ev)
        for (std::size_t i : events[ev]) merged.notes[i] = b.notes[i];
    }
    e = end;
  }
  if (taken == 0 || taken == differing) return std::nullopt;
  fingering::assign_right_hand(score, merged, chord_tolerance_s);
  return merged;
}

}  // namespace

bool rehearsable(fingering::Method method) { return method == fingering::Method::kWindow || method == fingering::Method::kGlobal; }

Rehearsal rehearse(const Score& score, const Fretboard& board, fingering::Plan first, fingering::HandrixOptions options,
                   int rounds, const ik::Anthropometry& body, const PerformOptions& perform_options,
                   const ik::MotionOptions& motion_options) {
  const fingering::Method method = first.method;
  if (rounds < 0 || rounds > 16) throw InputError("rehearse: rounds " + std::to_string(rounds) + " (0..16)");
  if (rounds > 0 && !rehearsable(method))
    throw InputError(std::string("rehearse: the ") + fingering::to_string(method) + " fingering takes no rehearsal (window or global do)");
  int round = 0;
  auto play = [&](fingering::Plan plan) {
    Rehearsal r;
    r.plan = std::move(plan);
    r.motion = std::make_unique<ik::Motion>(score, r.plan, board, body, motion_options);
    r.performance = perform(score, r.plan, *r.motion, board, perform_options);
    r.kept_round = round;
    return r;
  };
  // The first plan's warnings that are not about its chords (the caller's: "the file's fingering is
  // not used", ...) stand for every take; a take's chord warnings are rebuilt from its notes (a take
  // mixed from two plans has the chords of both).
  std::vector<std::string> general = first.warnings;
  for (const std::string& w : fingering::unplayable_warnings(score, first, options.chord_tolerance_s))
    if (auto it = std::find(general.begin(), general.end(), w); it != general.end()) general.erase(it);
  auto warn = [&](fingering::Plan& plan) {
    std::vector<std::string> w = general;
    for (std::string& c : fingering::unplayable_warnings(score, plan, options.chord_tolerance_s)) w.push_back(std::move(c));
    plan.warnings = std::move(w);
  };
  Rehearsal best = play(std::move(first));
  best.first_hits = best.performance.summary.hits;
  std::vector<fingering::AvoidedFingering> failed = failed_fingerings(score, best.plan, best.performance, options.chord_tolerance_s);
  // What was already avoided, by (note, string, fret, finger): a sorted set, not a scan per miss.
  auto key = [](const fingering::AvoidedFingering& a) { return std::tuple(a.note, a.string, a.fret, a.finger); };
  std::set<decltype(key(failed.front()))> known;
  for (const fingering::AvoidedFingering& a : options.avoid) known.insert(key(a));
  // Hands too slow for a shift the plan thought it could make: the re-plans price lack of time as
  // these hands need it (HandModel::rehearsal_too_fast_cost).
  if (std::any_of(best.performance.notes.begin(), best.performance.notes.end(),
                  [](const NoteOutcome& o) { return o.cause == MissCause::kTooFast; })) {
    fingering::HandModel& h = options.hand;
    h.too_fast_cost = std::max(h.too_fast_cost, h.rehearsal_too_fast_cost);
    h.too_fast_cost_per_s = std::max(h.too_fast_cost_per_s, h.rehearsal_too_fast_cost_per_s);
  }
  for (round = 1; round <= rounds; ++round) {
    std::size_t added = 0;
    for (const fingering::AvoidedFingering& a : failed)
      if (known.insert(key(a)).second) options.avoid.push_back(a), ++added;
    if (added == 0) break;  // nothing new to try: another round would play the same plan
    fingering::Plan replanned = fingering::plan_with(method, score, board, options);
    warn(replanned);
    Rehearsal next = play(std::move(replanned));
    best.rounds_played = round + 1;
    failed = failed_fingerings(score, next.plan, next.performance, options.chord_tolerance_s);
    // A new plan mends some passages and spoils others: the best of both, played again (what
    // sounds is always what the hands did with the plan they played).
    std::optional<Rehearsal> mixed;
    if (auto m = merge_passages(score, best.plan, best.performance, next.plan, next.performance, options.chord_tolerance_s)) {
      warn(*m);
      mixed = play(std::move(*m));
    }
    for (Rehearsal* r : {&next, mixed ? &*mixed : nullptr}) {
      if (!r || r->performance.summary.hits <= best.performance.summary.hits) continue;
      r->rounds_played = best.rounds_played;
      r->first_hits = best.first_hits;
      best = std::move(*r);
    }
  }
  return best;
}

Rehearsal rehearse(const Score& score, const Fretboard& board, fingering::Method method, fingering::HandrixOptions options,
                   int rounds, const ik::Anthropometry& body, const PerformOptions& perform_options,
                   const ik::MotionOptions& motion_options) {
  fingering::Plan first = fingering::plan_with(method, score, board, options);
  return rehearse(score, board, std::move(first), std::move(options), rounds, body, perform_options, motion_options);
}

}  // namespace gtr::perform
