// The live performance: what sounds, and when, as a keyboard plays into `guitarist live`.
//
// Each note-on has already been fingered by fingering::LiveFingerer (no future notes). This model
// says when that fingering can sound, given where the fretting hand is:
//  - an open string, or a fret the hand already covers (the fingerer kept the hand position, so a
//    finger hovers over that fret: one finger per fret), sounds at once;
//  - a fret at another hand position needs a shift along the neck. The shift takes as long as the
//    offline motion allows it (HandLimits::shift_duration_s, the limits ik::Motion holds): a
//    minimum-jerk move of D mm lasts
//        T = max(min_shift_s, 1.875 D / hand_speed_mm_s, sqrt(5.774 D / hand_accel_mm_s2))
//    (peak speed and peak acceleration of a minimum-jerk move). The finger does not wait for the
//    hand to land: it stretches toward its fret, up to `limits.finger_reach_mm` beyond its place in the
//    hand, and presses as soon as the hand is within that of its target. So a one-fret shift
//    sounds part-way through the hand's move (at the 12th fret, where a fret is narrower than the
//    reach, at once), a long jump only near its end;
//  - but never later than `max_delay_s` after the note-on: past it the player plucks anyway, and
//    what sounds is what the finger frets at that moment — the fret space it is over, stretched
//    as far as it reaches toward its target, on the hand's path — a wrong note (status kWrong,
//    cause kTooFast), unless the path happens to have it there.
// A shift lifts the fingers: strings fretted at the old position stop at the shift's start.
// Note-off damps its string, unless the sustain pedal (CC 64 >= 64) is down: then the string rings
// until the pedal comes up (or the string is plucked again). All-notes-off (CC 123) and all-sound-
// off (CC 120) damp every string at once and lift the pedal's hold.
//
// The live fingering asks first (reach(): how soon a finger can press at each hand position) and
// prefers what the hand reaches in time; move_to() sets the hand off with no note (a gathered
// chord, or where the next notes are likely, see LivePerformer).
//
// The hand starts unplaced: the first fretted note finds it already there (a player sets the hand
// before playing), so the first note is never wrong for want of a shift.
//
// Times are seconds on one clock the caller chooses (the audio stream's clock in `guitarist live`);
// positions along the neck in mm in the fretboard frame (y from the nut toward the body).
// Plain logic, no threads, no allocation after construction: one object per performance, used by
// one thread (the performer loop).
#pragma once

#include <array>
#include <cstdint>

#include "gtr/core/guitar.h"
#include "gtr/core/hand_limits.h"
#include "gtr/core/sound_event.h"
#include "gtr/fingering/handrix.h"
#include "gtr/fingering/plan.h"
#include "gtr/perform/performance.h"

namespace gtr::perform {

struct LiveHandsOptions {
  double max_delay_s = 0.050;        // a note sounds at most this long after its note-on
  double onset_tolerance_s = 0.050;  // right pitch within this of the note-on: a hit (mir_eval); later: late
  // LivePerformer: a note that cannot sound at once (its hand must move) waits up to this long for
  // the rest of its chord, so the chord gets one shape, not its first note's (the hand starts
  // moving at once). Counts toward the note's delay; never more than max_delay_s. 0: no waiting.
  double gather_s = 0.0;
  // LivePerformer: keys that come at the same instant are one chord, decided together once the
  // clock passes that instant (on_time(now), which the performer loop calls in the same pass as it
  // pops them: no added latency). The chord gets one shape when one hand holds it in time; else
  // its notes are played as they came, each around those sounded. false: each key on arrival.
  // live_sweep (all files / first 45 s): 97.69 / 98.32 % hit one by one, 98.11 / 98.63 together.
  bool same_instant_chords = true;
  // LivePerformer (with same_instant_chords): a chord whose hand must move is not pressed before
  // the hand gets there, so until then it stays open: the hand sets off at once toward its shape,
  // and a key of the same chord that comes meanwhile (a keyboard's chord arrives over a few ms) is
  // voiced with it, the hand turning if the new shape lies elsewhere. Adds no delay: the chord
  // sounds when its fingers can press, as it would have. false: decided at its instant.
  bool revoice_until_pressed = true;
  // LivePerformer (with same_instant_chords): where the same context (the last three events) led
  // to a chord before, and this event begins with the same key, its keys wait for the rest of it
  // (up to as long as they took then, 1 ms more, at most 15 ms) and are decided together. A key
  // no chord is known to follow waits for nothing, so a single note has no added latency.
  bool expect_chords = true;
  // With expect_chords: a context of the last event alone (and the chord's first key) also
  // names an expected chord where the last three events are new. More chords gathered, more
  // single notes kept waiting for a chord that does not come (live_sweep --spread 5: 97.97 ->
  // 98.04 % hit; single notes needing no shift sounded later than asked 58 -> 415 of 14,720).
  bool expect_after_one_event = false;
  // The hand's human limits, the offline motion's (hand_speed_mm_s, hand_accel_mm_s2, min_shift_s for
  // the shift; finger_reach_mm, how far a fingertip stretches beyond its place in the hand).
  HandLimits limits;
};

// Up to this many SoundEvents come out of one call (damps of lifted strings plus the plucks of a chord).
inline constexpr int kMaxLiveEvents = 4 * kStrings + 2;

struct LiveEvents {
  std::array<SoundEvent, kMaxLiveEvents> items{};
  int count = 0;
  void add(const SoundEvent& e) {
    if (count < kMaxLiveEvents) items[static_cast<std::size_t>(count++)] = e;
  }
};

// What became of one note-on.
struct LiveNote {
  double asked_s = 0.0;  // the note-on
  int pitch = 60;        // asked
  int velocity = 80;
  fingering::NoteFingering fingering;  // the LiveFingerer's decision (fret -1: no string plays it)
  bool needs_shift = false;            // the hand had to move along the neck
  double arrival_s = 0.0;              // when the finger is (or would have been) on its fret
  double sounded_s = 0.0;              // when the string is plucked: min(arrival, asked + max_delay)
  int sounded_fret = 0;                // what the finger frets at sounded_s (== fingering.fret unless wrong)
  int sounded_pitch = 60;
  NoteStatus status = NoteStatus::kHit;  // kHit, kLate (right pitch past the tolerance), kWrong, kMissed (no string)
  MissCause cause = MissCause::kNone;    // kTooFast for a shift that could not arrive in time
  double fingertip_error_mm = 0.0;       // along the neck, from the fret it sounded to the fret asked
  // A key doubling a pitch its chord already sounds: played once, on that note's string; its
  // outcome is that note's (LivePerformer).
  bool unison_copy = false;
};

// The note as a Score note with its planned string, fret and finger, starting at `onset_s` (the
// report counts from when it was asked, the window from when it sounded).
inline Note score_note(const LiveNote& n, double onset_s, double duration_s = 0.0) {
  Note note;
  note.onset_s = onset_s;
  note.duration_s = duration_s;
  note.pitch = n.pitch;
  note.velocity = n.velocity;
  note.string = n.fingering.string;
  note.fret = n.fingering.fret;
  note.finger = n.fingering.finger;
  return note;
}

class LiveHands {
 public:
  explicit LiveHands(const Fretboard& board, const LiveHandsOptions& options = {});

  // A note-on at `t_s` fingered as `f`. Fills `note` and appends the events to `out` (times >= the
  // ones given before, except that a delayed pluck may be later than a following note's events:
  // the caller keeps them sorted).
  // `start_s` (>= t_s; default t_s): when the hands learn of it (a gathered chord is decided at the
  // end of its window): no shift toward it starts earlier, it sounds no earlier.
  void on_note(int pitch, int velocity, const fingering::NoteFingering& f, double t_s, LiveNote& note, LiveEvents& out,
               double start_s = -1.0);
  // Starts the hand toward hand position `position` at `t_s` (no note sounds; the fingers lift, as
  // for any shift): a chord still gathering, or where the next notes are likely. Nothing when the
  // hand is unplaced or already at or heading there.
  void move_to(int position, double t_s, LiveEvents& out);
  // Strings fretted (sounding a stopped note) now: a shift would lift them.
  bool fretting() const;
  // A note-off: damps the string sounding `pitch` (or holds it while the pedal is down).
  void on_note_off(int pitch, double t_s, LiveEvents& out);
  // CC 64.
  void on_sustain(bool down, double t_s, LiveEvents& out);
  // CC 123 / CC 120.
  void all_notes_off(double t_s, LiveEvents& out);

  // What the hands can do for a note-on at `t_s`: for each hand position, how long before a finger
  // there can press (a shift from where the hand is on its path now, as on_note would start it),
  // and the max delay. For the live fingering (fingering::LiveFingerer::on_note).
  void reach(double t_s, fingering::LiveReach& out) const;

  // Where the index finger's fret is along the neck at t (mm from the nut, fretboard y), on the
  // shift path; and the hand position it is at or heading to. -1 while unplaced.
  double hand_y_mm(double t_s) const;
  int hand_position() const { return target_position_; }
  bool sustain() const { return sustain_; }
  const LiveHandsOptions& options() const { return options_; }

 private:
  // The fret space (1..max) whose wire is the first at or beyond y (mm from the nut).
  int fret_space_at(double y_mm) const;
  // The earliest time >= t_s at which the hand is within the finger's reach of the end of its
  // current path (y1): when a finger whose hand is heading there can press.
  double reach_time_s(double t_s) const;
  // How far (fretboard y, mm, signed) a fingertip is from its target at t when its hand is heading
  // for y1: the hand's remaining offset less the finger's reach, 0 once within reach.
  double finger_offset_mm(double t_s) const;
  void damp(int string, double t_s, LiveEvents& out);

  const Fretboard* board_;
  LiveHandsOptions options_;
  // The hand's path: from y0 (at t0) to y1 (at t1), minimum jerk; constant outside.
  double y0_mm_ = 0.0, y1_mm_ = 0.0, t0_s_ = 0.0, t1_s_ = 0.0;
  int target_position_ = -1;
  bool sustain_ = false;
  struct StringState {
    int pitch = -1;  // asked pitch the string is sounding for, -1 silent
    int fret = 0;    // fret it sounds at (0 open)
    double plucked_s = 0.0;
    bool held_by_pedal = false;  // its key is up, the pedal keeps it ringing
  };
  std::array<StringState, kStrings> strings_{};  // index 0 = string 1
};

}  // namespace gtr::perform
