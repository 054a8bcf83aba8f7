#include "gtr/perform/performance.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "voices.h"

namespace gtr::perform {

const char* to_string(NoteStatus s) {
  switch (s) {
    case NoteStatus::kHit:
      return "hit";
    case NoteStatus::kWrong:
      return "wrong";
    case NoteStatus::kMissed:
      return "missed";
    case NoteStatus::kLate:
      return "late";
  }
  return "?";
}

const char* to_string(MissCause c) {
  switch (c) {
    case MissCause::kNone:
      return "none";
    case MissCause::kOutOfReach:
      return "out of reach";
    case MissCause::kTooFast:
      return "too fast";
    case MissCause::kJointLimit:
      return "joint limit";
    case MissCause::kCollision:
      return "collision";
    case MissCause::kNotPlucked:
      return "not plucked";
    case MissCause::kUnison:
      return "unison on one string";
    case MissCause::kSharedString:
      return "string shared in the chord";
    case MissCause::kSpan:
      return "beyond the hand's span in its chord";
    case MissCause::kNoFinger:
      return "no finger left in its chord";
  }
  return "?";
}

const char* cannot_play(const fingering::NoteFingering& planned, const NoteOutcome& outcome) {
  if (outcome.status == NoteStatus::kHit) return nullptr;
  if (outcome.cause == MissCause::kUnison || outcome.cause == MissCause::kSharedString ||
      outcome.cause == MissCause::kSpan || outcome.cause == MissCause::kNoFinger)
    return to_string(outcome.cause);
  if (planned.unplayable != fingering::Unplayable::kNone) return fingering::to_string(planned.unplayable);
  return nullptr;
}

namespace {

// A string set sounding by a plucking finger, as measured on the posed hands.
struct Sounded {
  double time_s;
  int string;
  int pitch;
  bool muted;
  std::size_t note = SIZE_MAX;  // the planned note this stroke was for
};

}  // namespace

Summary score_events(const Score& score, const std::vector<SoundEvent>& events, double tol) {
  EventScorer scorer(score, tol);
  scorer.add(events, std::numeric_limits<double>::infinity());
  return scorer.finish();
}

EventScorer::EventScorer(const Score& score, double onset_tolerance_s) : score_(score), tol_(onset_tolerance_s) {}

void EventScorer::add(std::span<const SoundEvent> events, double until_s) {
  for (const SoundEvent& e : events)
    if (e.kind == SoundKind::kPluck || e.kind == SoundKind::kMute)
      plucks_.push_back({e.time_s, e.pitch, e.kind == SoundKind::kMute, false}), ++sounded_;
  match(until_s);
}

// One-to-one, per pitch in time order: with equal pitches and a symmetric window, taking the
// earliest unmatched candidate within the window is a maximum matching.
void EventScorer::match(double until_s) {
  for (; next_note_ < score_.notes.size(); ++next_note_) {
    const Note& n = score_.notes[next_note_];
    if (!(n.onset_s + tol_ < until_s)) break;  // a pluck it may take is still to come
    while (lo_ < plucks_.size() && plucks_[lo_].time_s < n.onset_s - tol_) ++lo_;
    for (std::size_t k = lo_; k < plucks_.size() && plucks_[k].time_s <= n.onset_s + tol_; ++k) {
      if (plucks_[k].used || plucks_[k].muted || plucks_[k].pitch != n.pitch) continue;
      plucks_[k].used = true;
      ++matched_;
      break;
    }
  }
  // No later note looks before lo_.
  if (lo_ > 4096 && lo_ * 2 > plucks_.size()) {
    plucks_.erase(plucks_.begin(), plucks_.begin() + static_cast<std::ptrdiff_t>(lo_));
    lo_ = 0;
  }
}

Summary EventScorer::finish() {
  match(std::numeric_limits<double>::infinity());
  Summary s;
  s.notes = score_.notes.size();
  s.sounded = sounded_;
  s.hits = matched_;
  s.precision = s.sounded ? static_cast<double>(matched_) / static_cast<double>(s.sounded) : (s.notes ? 0.0 : 1.0);
  s.recall = s.notes ? static_cast<double>(matched_) / static_cast<double>(s.notes) : 1.0;
  s.f1 = s.precision + s.recall > 0 ? 2 * s.precision * s.recall / (s.precision + s.recall) : 0.0;
  return s;
}

Performance perform(const Score& score, const fingering::Plan& plan, const ik::Motion& motion, const Fretboard& board,
                    const PerformOptions& options) {
  std::vector<Sound> sounds;
  return perform_sounds(score, plan, motion, board, options, sounds);
}

namespace {

// Planned notes per string (index 1..6), by onset.
using NotesByString = std::array<std::vector<std::size_t>, kStrings + 1>;

// 1. What the plucking hand crosses, and what the fretting hand does there at that instant, each
// crossing matched to the planned note on its string nearest in time.
std::vector<Sounded> sounded_strings(const Score& score, const ik::Motion& motion, const Fretboard& board,
                                     const NotesByString& by_string, const PerformOptions& options) {
  std::vector<Sounded> sounded;
  const double end_s = std::max(motion.duration_s(), score.length_s) + options.late_limit_s;
  // From the window before the first note's, late_limit_s earlier (a stroke crosses its string
  // about its note's onset; a passage of a long piece is not scanned from the piece's start).
  const double first_onset_s = score.notes.empty() ? 0.0 : score.notes.front().onset_s;
  const double scan_from_s =
      std::max(0.0, std::floor((first_onset_s - options.late_limit_s) / options.scan_window_s) * options.scan_window_s);
  for (double t0 = scan_from_s; t0 < end_s; t0 += options.scan_window_s) {
    const ik::Crossings crossings = motion.crossings(t0, t0 + options.scan_window_s);
    for (int k = 0; k < crossings.count; ++k) {
      const ik::Crossing& c = crossings.items[static_cast<std::size_t>(k)];
      if (c.depth_mm < 0.0 || c.string < 1 || c.string > kStrings) continue;  // passed over it
      const ik::StringContact sc = motion.contact(c.time_s).strings[static_cast<std::size_t>(c.string - 1)];
      Sounded s{c.time_s, c.string, board.open_pitch(c.string), false};
      if (sc.state == ik::PressState::kPressing)
        s.pitch = board.pitch(c.string, sc.fret);
      else if (sc.state == ik::PressState::kTouching)
        s.pitch = board.pitch(c.string, sc.fret), s.muted = true;
      // by_string is in onset order: only the notes within late_limit_s of the crossing are looked
      // at (a scan of the whole string made long pieces quadratic).
      double best = options.late_limit_s;
      const auto& on_string = by_string[static_cast<std::size_t>(c.string)];
      auto first = std::lower_bound(on_string.begin(), on_string.end(), c.time_s - best,
                                    [&](std::size_t i, double t) { return score.notes[i].onset_s < t; });
      for (auto it = first; it != on_string.end() && score.notes[*it].onset_s <= c.time_s + options.late_limit_s;
           ++it) {
        const double d = std::abs(score.notes[*it].onset_s - c.time_s);
        if (d <= best) best = d, s.note = *it;
      }
      sounded.push_back(s);
    }
  }
  return sounded;
}

// 2. Sounds for the synth: each lasts as long as its note was meant to.
void to_sounds(const Score& score, const std::vector<Sounded>& sounded, const PerformOptions& options,
               std::vector<Sound>& sounds) {
  sounds.clear();
  sounds.reserve(sounded.size());
  for (const Sounded& s : sounded) {
    SoundEvent e;
    e.time_s = s.time_s;
    e.string = s.string;
    e.pitch = s.pitch;
    e.kind = s.muted ? SoundKind::kMute : SoundKind::kPluck;
    double end = s.time_s + options.unmatched_ring_s;
    if (s.note != SIZE_MAX) {
      const Note& n = score.notes[s.note];
      e.velocity = static_cast<float>(std::clamp(n.velocity, 1, 127)) / 127.0f;
      end = std::max(n.onset_s + n.duration_s, s.time_s + 0.05);
    }
    sounds.push_back({e, end, s.note});
  }
}

// The IK's planned fret target of note i (matched by string, fret and onset), or null.
const ik::Motion::FretTarget* target_of(const Score& score, const fingering::Plan& plan, const ik::Motion& motion,
                                        std::size_t i) {
  const auto& targets = motion.fret_targets();
  const ik::Motion::FretTarget* best = nullptr;
  const double onset = score.notes[i].onset_s;
  auto it = std::lower_bound(targets.begin(), targets.end(), onset - 0.1,
                             [](const ik::Motion::FretTarget& a, double v) { return a.onset_s < v; });
  for (; it != targets.end() && it->onset_s <= onset + 0.1; ++it)
    if (it->string == plan.notes[i].string && it->fret == plan.notes[i].fret &&
        (!best || std::abs(it->onset_s - onset) < std::abs(best->onset_s - onset)))
      best = &*it;
  return best;
}

// Why note i was not hit, as far as the hands tell: `s` what sounded for it (null: nothing), `sc`
// what the fretting hand did on its string at its onset.
MissCause miss_cause(const Score& score, const fingering::Plan& plan, const ik::Motion& motion, std::size_t i,
                     const Sounded* s, const ik::StringContact& sc) {
  const fingering::NoteFingering& f = plan.notes[i];
  if (!s) return MissCause::kNotPlucked;
  if (sc.finger != 0 && sc.finger != f.finger && f.fret > 0) return MissCause::kCollision;
  // An open string sounded something else: a fretting finger was on it.
  if (f.fret <= 0) return sc.state != ik::PressState::kNone ? MissCause::kCollision : MissCause::kNotPlucked;
  const ik::Motion::FretTarget* t = target_of(score, plan, motion, i);
  if (!t) return MissCause::kOutOfReach;
  // What the IK knew when it planned this note.
  constexpr double kReachTolMm = 0.5;
  const double lead = motion.options().press_lead_s;
  if (t->settled_miss_mm > kReachTolMm) return t->arm_clamped ? MissCause::kJointLimit : MissCause::kOutOfReach;
  if (t->pressed_at_s > t->onset_s - lead + 1e-6 || t->hand_arrival_s > t->onset_s ||
      t->palm_arrival_s > t->onset_s - lead + 1e-6)
    return MissCause::kTooFast;
  if (sc.finger != 0 && sc.finger != t->finger) return MissCause::kCollision;
  return MissCause::kOutOfReach;  // reachable once settled, yet not on the string at the pluck
}

// 3. Note i against what sounded on its string (`for_note`: the strokes matched to it).
NoteOutcome judge_note(const Score& score, const fingering::Plan& plan, const ik::Motion& motion,
                       const NotesByString& by_string, const std::vector<const Sounded*>& for_note, std::size_t i,
                       const PerformOptions& options) {
  const Note& n = score.notes[i];
  const fingering::NoteFingering& f = plan.notes[i];
  NoteOutcome o;
  const Sounded* s = nullptr;
  for (const Sounded* cand : for_note)
    if (!s || std::abs(cand->time_s - n.onset_s) < std::abs(s->time_s - n.onset_s)) s = cand;
  // The posed hand at the onset: what its fingertip really does, and how far it is from the target.
  ik::MotionFrame frame;
  motion.pose(n.onset_s, frame);
  const ik::Contact at_onset = motion.contact(frame);
  const ik::StringContact& sc = at_onset.strings[static_cast<std::size_t>(std::clamp(f.string, 1, kStrings) - 1)];
  const auto& left = frame.solve[static_cast<std::size_t>(ik::Side::kLeft)];
  if (f.fret > 0 && f.finger >= 1 && f.finger <= 4)
    o.fingertip_error_mm = left.fingers[static_cast<std::size_t>(f.finger)].distance_mm;
  if (s) {
    o.sounded_pitch = s->pitch;
    o.sounded_onset_s = s->time_s;
    o.sounded_muted = s->muted;
    const bool right_pitch = !s->muted && s->pitch == n.pitch;
    const double dt = std::abs(s->time_s - n.onset_s);
    o.status =
        right_pitch ? (dt <= options.onset_tolerance_s ? NoteStatus::kHit : NoteStatus::kLate) : NoteStatus::kWrong;
  } else {
    o.status = NoteStatus::kMissed;
  }
  if (o.status == NoteStatus::kHit) return o;
  o.cause = miss_cause(score, plan, motion, i, s, sc);
  // No sound of its own while another note of its chord is on its string: that note took the
  // string's one stroke (the hands' cause stands for a note that sounded wrong).
  if (s) return o;
  const auto& on_string = by_string[static_cast<std::size_t>(std::clamp(f.string, 1, kStrings))];
  for (auto it = std::lower_bound(on_string.begin(), on_string.end(), n.onset_s - options.chord_tolerance_s,
                                  [&](std::size_t j, double t) { return score.notes[j].onset_s < t; });
       it != on_string.end() && score.notes[*it].onset_s <= n.onset_s + options.chord_tolerance_s; ++it)
    if (*it != i) {
      o.cause = score.notes[*it].pitch == n.pitch ? MissCause::kUnison : MissCause::kSharedString;
      break;
    }
  return o;
}

}  // namespace

Performance perform_sounds(const Score& score, const fingering::Plan& plan, const ik::Motion& motion,
                           const Fretboard& board, const PerformOptions& options, std::vector<Sound>& sounds) {
  Performance out;
  const std::size_t n_notes = std::min(score.notes.size(), plan.notes.size());
  out.notes.resize(score.notes.size());
  NotesByString by_string;
  for (std::size_t i = 0; i < n_notes; ++i)
    by_string[static_cast<std::size_t>(std::clamp(plan.notes[i].string, 1, kStrings))].push_back(i);

  const std::vector<Sounded> sounded = sounded_strings(score, motion, board, by_string, options);
  to_sounds(score, sounded, options, sounds);
  out.events = schedule_voices(sounds);
  std::vector<std::vector<const Sounded*>> for_note(score.notes.size());
  for (const Sounded& s : sounded)
    if (s.note != SIZE_MAX) for_note[s.note].push_back(&s);
  for (std::size_t i = 0; i < n_notes; ++i)
    out.notes[i] = judge_note(score, plan, motion, by_string, for_note[i], i, options);

  // 4. Summary over notes.
  out.summary = score_events(score, out.events, options.onset_tolerance_s);
  out.summary.hits = 0;
  for (const NoteOutcome& o : out.notes) {
    out.summary.hits += o.status == NoteStatus::kHit;
    out.summary.wrong += o.status == NoteStatus::kWrong;
    out.summary.missed += o.status == NoteStatus::kMissed;
    out.summary.late += o.status == NoteStatus::kLate;
  }
  return out;
}

}  // namespace gtr::perform
