// The performance: what actually sounds when the posed hands play the plan.
//
// A string sounds when a plucking finger crosses it (ik::Motion::crossings); its pitch is what the
// fretting hand does on that string at that instant (ik::Motion::contact): the fret under a finger
// that presses it, muted when a finger only touches it, the open string when no finger is on it.
// Nothing is corrected afterwards: when the hand misses, the wrong note is what the synth receives.
// The report compares what sounded with the input, note by note (mir_eval's convention: a hit is
// the right pitch within 50 ms of the onset).
//
// Plain functions over plain data; any thread.
#pragma once

#include <optional>
#include <span>
#include <string>
#include <vector>

#include "gtr/core/guitar.h"
#include "gtr/core/score.h"
#include "gtr/core/sound_event.h"
#include "gtr/fingering/plan.h"
#include "gtr/ik/motion.h"

namespace gtr::perform {

struct PerformOptions {
  double onset_tolerance_s = 0.050;  // a hit sounds the right pitch within this of the onset
  double late_limit_s = 0.500;       // right pitch later than the tolerance but within this: late
  double scan_window_s = 0.050;      // crossings are gathered in windows this long
  double unmatched_ring_s = 0.400;   // a sound that belongs to no note is damped after this
  double chord_tolerance_s = 0.025;  // onsets this close are one chord (as the fingering groups them)
};

enum class NoteStatus { kHit, kWrong, kMissed, kLate };
const char* to_string(NoteStatus s);

// Why a note was not hit, as far as the hands tell. The last two are notes the model cannot play
// as written: the plan put them on a string another note of the same chord also sounds (kUnison:
// the same pitch, as two voices of an arrangement meet, sounds once; kSharedString: a different
// pitch, in a chord of more notes than free strings). The live path leaves such notes out as a
// guitarist does (fingering::HandrixOptions::live_as_played): kSharedString, and kSpan / kNoFinger
// for a note no hand holds with its chord's other notes (beyond the span, no finger left).
enum class MissCause {
  kNone,
  kOutOfReach,
  kTooFast,
  kJointLimit,
  kCollision,
  kNotPlucked,
  kUnison,
  kSharedString,
  kSpan,
  kNoFinger
};
const char* to_string(MissCause c);

struct NoteOutcome {
  NoteStatus status = NoteStatus::kMissed;
  std::optional<int> sounded_pitch;  // what sounded on the planned string near the onset
  std::optional<double> sounded_onset_s;
  bool sounded_muted = false;       // a dead thud rather than a pitch
  double fingertip_error_mm = 0.0;  // fretting fingertip to its target at the onset (0 open)
  MissCause cause = MissCause::kNone;
};

struct Summary {
  std::size_t notes = 0, sounded = 0, hits = 0, wrong = 0, missed = 0, late = 0;
  double precision = 0, recall = 0, f1 = 0;  // over notes, mir_eval onset/pitch matching
};

struct Performance {
  std::vector<SoundEvent> events;  // for the synth, sorted by time
  std::vector<NoteOutcome> notes;  // parallel to Score::notes
  Summary summary;
};

Performance perform(const Score& score, const fingering::Plan& plan, const ik::Motion& motion, const Fretboard& board,
                    const PerformOptions& options = {});

// Why a note that was not hit is one the model cannot play as written, or nullptr when the hands
// could have: a unison on one string, a string shared in the chord (MissCause), or a chord the
// optimiser found no playable way for (fingering::Unplayable).
const char* cannot_play(const fingering::NoteFingering& planned, const NoteOutcome& outcome);

// Precision/recall/F1 of sounded plucks against the score (pitch equal, onset within tolerance,
// one-to-one). Exposed for tests and for the ideal performance.
Summary score_events(const Score& score, const std::vector<SoundEvent>& events, double onset_tolerance_s);

// score_events with the events handed over a stretch at a time (the performance stream): the same
// summary, keeping only the plucks a note still to be matched may take.
class EventScorer {
 public:
  EventScorer(const Score& score, double onset_tolerance_s);
  // Events in time order, continuing the last add's; every later one at `until_s` or after.
  void add(std::span<const SoundEvent> events, double until_s);
  Summary finish();  // `hits` counts the plucks matched to notes

 private:
  void match(double until_s);  // the notes every pluck they may take is known for
  struct Pluck {
    double time_s;
    int pitch;
    bool muted;
    bool used;
  };
  const Score& score_;
  double tol_;
  std::vector<Pluck> plucks_;  // from the first a later note may take
  std::size_t lo_ = 0, next_note_ = 0, sounded_ = 0, matched_ = 0;
};

}  // namespace gtr::perform
