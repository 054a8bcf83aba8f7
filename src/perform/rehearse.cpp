#include "gtr/perform/rehearse.h"

#include <algorithm>
#include <memory>
#include <string>

#include "gtr/core/error.h"
#include "gtr/fingering/planner.h"
#include "passages.h"

namespace gtr::perform {

std::vector<fingering::AvoidedFingering> failed_fingerings(const Score& score, const fingering::Plan& plan,
                                                           const Performance& performance, double chord_tolerance_s) {
  return detail::failed_fingerings_in(score, plan, performance, chord_tolerance_s, 0, score.notes.size());
}

std::vector<fingering::AvoidedFingering> detail::failed_fingerings_in(const Score& score, const fingering::Plan& plan,
                                                                      const Performance& performance,
                                                                      double chord_tolerance_s, std::size_t from,
                                                                      std::size_t to) {
  std::vector<fingering::AvoidedFingering> out;
  const std::size_t n = std::min({performance.notes.size(), plan.notes.size(), score.notes.size()});
  for (std::size_t i = from; i < std::min(n, to); ++i) {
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

using namespace detail;

bool rehearsable(fingering::Method method) {
  return method == fingering::Method::kWindow || method == fingering::Method::kGlobal;
}

Rehearsal rehearse(const Score& score, const Fretboard& board, fingering::Plan first, fingering::HandrixOptions options,
                   int rounds, const ik::Anthropometry& body, const PerformOptions& perform_options,
                   const ik::MotionOptions& caller_motion_options) {
  const ik::MotionOptions motion_options = with_solve_memo(caller_motion_options);
  const fingering::Method method = first.method;
  if (rounds < 0 || rounds > 16) throw InputError("rehearse: rounds " + std::to_string(rounds) + " (0..16)");
  if (rounds > 0 && !rehearsable(method))
    throw InputError(std::string("rehearse: the ") + fingering::to_string(method) +
                     " fingering takes no rehearsal (window or global do)");
  auto play_whole = [&](fingering::Plan plan, int round) {
    Rehearsal r;
    r.plan = std::move(plan);
    r.motion = std::make_unique<ik::Motion>(score, r.plan, board, body, motion_options);
    r.performance = perform(score, r.plan, *r.motion, board, perform_options);
    r.kept_round = round;
    return r;
  };
  // The first plan's warnings that are not about its chords (the caller's: "the file's fingering is
  // not used", ...) stand for every take; a take's chord warnings are rebuilt from its notes (a take
  // mixed from several re-plans has the chords of each).
  std::vector<std::string> general = first.warnings;
  for (const std::string& w : fingering::unplayable_warnings(score, first, options.chord_tolerance_s))
    if (auto it = std::find(general.begin(), general.end(), w); it != general.end()) general.erase(it);
  Rehearsal best = play_whole(std::move(first), 0);
  best.first_hits = best.performance.summary.hits;
  if (rounds == 0) return best;
  // Hands too slow for a shift the plan thought it could make: the re-plans price lack of time as
  // these hands need it (HandModel::rehearsal_too_fast_cost).
  if (std::any_of(best.performance.notes.begin(), best.performance.notes.end(),
                  [](const NoteOutcome& o) { return o.cause == MissCause::kTooFast; })) {
    fingering::HandModel& h = options.hand;
    h.too_fast_cost = std::max(h.too_fast_cost, h.rehearsal_too_fast_cost);
    h.too_fast_cost_per_s = std::max(h.too_fast_cost_per_s, h.rehearsal_too_fast_cost_per_s);
  }
  PassageRehearsal passages(score, board, method, options, body, perform_options, motion_options);
  fingering::Plan plan = best.plan;
  Performance judged;  // what the hands did, note by note: the first take, then each kept passage's
  judged.notes = best.performance.notes;
  const PassageRehearsal::Rounds done = passages.run_rounds(rounds, 0, score.notes.size(), 0, plan, judged, best);
  const int rounds_played = done.played + 1, last_kept = done.last_kept;
  best.rounds_played = rounds_played;
  if (last_kept == 0) return best;
  // The kept passages played by the hands over the whole piece: what sounds is what they did with
  // the plan they played, kept when it hits more than the first take.
  fingering::assign_right_hand(score, plan, options.chord_tolerance_s);
  std::vector<std::string> w = general;
  for (std::string& c : fingering::unplayable_warnings(score, plan, options.chord_tolerance_s))
    w.push_back(std::move(c));
  plan.warnings = std::move(w);
  Rehearsal last = play_whole(std::move(plan), last_kept);
  if (last.performance.summary.hits <= best.performance.summary.hits) return best;
  last.rounds_played = rounds_played;
  last.first_hits = best.first_hits;
  last.passages_tried = best.passages_tried;
  last.passages_kept = best.passages_kept;
  last.passage_notes = best.passage_notes;
  return last;
}

Rehearsal rehearse(const Score& score, const Fretboard& board, fingering::Method method,
                   fingering::HandrixOptions options, int rounds, const ik::Anthropometry& body,
                   const PerformOptions& perform_options, const ik::MotionOptions& motion_options) {
  fingering::Plan first = fingering::plan_with(method, score, board, options);
  return rehearse(score, board, std::move(first), std::move(options), rounds, body, perform_options, motion_options);
}

}  // namespace gtr::perform
