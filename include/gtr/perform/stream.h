// The performance a window at a time, ahead of the playhead: fingering rehearsal, the hands'
// motion and the contact check on a horizon of a few seconds, handing over the sound events, the
// notes' outcomes and the hands for each window as it is done, and keeping nothing of it after.
// `play` takes the windows as the music needs them (it sounds once the first short window is
// done: a few events, whatever the piece; the windows after it grow, each performed while the one
// before plays, up to window_s); `render` runs the same stream as fast as it goes
// (perform_streamed), so what `render` writes is what `play` plays.
//
// A window's hands are a Motion of its notes and of the notes around it: from `context_s` before
// (at least three events: what the hands last played shapes how they come into the window) to
// `ahead_s` past it (what they prepare for). What sounds in a window is what its hands did. Its
// poses stand for the window's own stretch of time; the next window's motion takes over at the
// seam from the pose the last one left (ik::Motion::take_over_from: each window's Motion is
// planned afresh, and an idle finger's anticipation reaches past the look-ahead, so the two differ
// there; a short lead-in blends one into the other within the joints' speed limits, and the
// contact check measures the blended hands). The picture, `pose` and the video read the windows'
// motions in turn (ik::MotionSequence).
//
// The fingering of the whole piece is planned first (the window mode's fixed-lag search: cheap
// and flat in memory); rehearsal then re-plans passages around each window's misses, never before
// the window's start (what was played stays played).
//
// Plain data and functions; one thread at a time.
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "gtr/core/guitar.h"
#include "gtr/core/run_tasks.h"
#include "gtr/core/score.h"
#include "gtr/core/sound_event.h"
#include "gtr/fingering/handrix.h"
#include "gtr/fingering/plan.h"
#include "gtr/ik/motion.h"
#include "gtr/perform/performance.h"
#include "gtr/perform/rehearse.h"

namespace gtr::perform {

struct StreamOptions {
  double first_window_s = 1.0;  // the first window (short: the first sound waits for it)
  // ... and at most this many note events (chords; 0: no cap): the first sound waits for its
  // rehearsal, whose cost follows its notes, not its length (a dense start is a long wait).
  std::size_t first_window_events = 3;
  double window_s = 16.0;  // the longest later one (longer: less of each motion is context)
  // Each later window is at most this many times as long as the one before (up to window_s; 0:
  // window_s at once): a window is performed while the one before plays, so it must not take
  // longer than that one lasts (a late window is a dropout in `play`).
  double growth = 2.0;
  double context_s = 1.5;  // a window's motion starts this long before it
  double ahead_s = 1.5;    // ... and reads this long past it
  // perform_streamed keeps every window's hands (Rehearsal::windows); memory then grows with the
  // piece (the app's picture, video and BVH take the windows as they come instead).
  bool keep_motion = false;
  // perform_streamed keeps the whole piece's sound events (Performance::events); without, the
  // caller takes them chunk by chunk (a WAV rendered as the stream goes: memory stays flat).
  bool keep_events = true;
  // How a rehearsed passage's two takes are played (gtr/core/run_tasks.h; empty: one after the
  // other); the app plays them side by side: the first window's rehearsal is what `play` waits for
  // before it sounds.
  RunTasks run_takes;
};

struct StreamChunk {
  double from_s = 0.0, to_s = 0.0;                  // its stretch of the piece (the last: to +inf)
  std::size_t first_note = 0, end_note = 0;         // the score's notes it played
  std::vector<fingering::NoteFingering> fingering;  // their fingering as played
  std::vector<NoteOutcome> outcomes;                // what the hands did with them
  std::vector<SoundEvent> events;                   // the synth's events from 10 ms before from_s to 10 ms
                                                    // before to_s, by time (in order across chunks)
  double events_until_s = 0.0;                      // every later chunk's events are at this time or after
  std::shared_ptr<const ik::Motion> motion;         // the hands, for t in [from_s, to_s)
};

class PerformanceStream {
 public:
  // `first`: the whole piece's plan (its method is re-planned with); `rounds`: rehearsal rounds
  // per window (0..16; 0 plays the plan as it is).
  PerformanceStream(const Score& score, const Fretboard& board, fingering::Plan first,
                    fingering::HandrixOptions options, int rounds, const ik::Anthropometry& body = {},
                    const PerformOptions& perform_options = {}, const ik::MotionOptions& motion_options = {},
                    const StreamOptions& stream = {});
  ~PerformanceStream();
  PerformanceStream(const PerformanceStream&) = delete;
  PerformanceStream& operator=(const PerformanceStream&) = delete;

  // The next window; false when the piece is done.
  bool next(StreamChunk& out);
  bool done() const;
  // The plan of the notes played so far (later ones may still change) and the first plan's hits
  // so far, and the rehearsal's account (passages tried, kept, notes played in them).
  const fingering::Plan& plan() const;
  const Rehearsal& account() const;
  // The plan and every note's outcome (those the chunks handed over: a window never changes what
  // was played before it), moved out once the stream is done (no copy of the whole piece's).
  fingering::Plan take_plan();
  std::vector<NoteOutcome> take_outcomes();

 private:
  struct State;
  std::unique_ptr<State> s_;
};

// What perform_streamed returns, built from the chunks as they come (perform_streamed, and `play
// --report`, which writes it once the stream is done): the outcomes, the events (with
// stream.keep_events), the windows' motions (stream.keep_motion) and the summary. `first`: the
// plan the stream starts from (its warnings); the score outlives the record.
class StreamRecord {
 public:
  StreamRecord(const Score& score, const fingering::Plan& first, double chord_tolerance_s,
               const PerformOptions& perform_options = {}, const StreamOptions& stream = {});
  void add(const StreamChunk& chunk);
  // Once `stream` is done (it gives up its plan): Rehearsal's fields as perform_streamed fills them.
  Rehearsal finish(PerformanceStream& stream);

 private:
  const Score& score_;
  double tolerance_;
  bool keep_events_;
  std::vector<std::string> general_;  // the first plan's warnings not about its chords
  EventScorer scorer_;
  Rehearsal r_;
};

// The stream run to its end: the plan as played, every window's events (with
// stream.keep_events) and outcomes (summary over the piece), the windows' motions with
// stream.keep_motion. Rehearsal's fields as perform::rehearse fills them (`motion` stays null).
// `each` sees every chunk as it is done (e.g. to render its events).
Rehearsal perform_streamed(const Score& score, const Fretboard& board, fingering::Plan first,
                           fingering::HandrixOptions options, int rounds, const ik::Anthropometry& body = {},
                           const PerformOptions& perform_options = {}, const ik::MotionOptions& motion_options = {},
                           const StreamOptions& stream = {}, const std::function<void(const StreamChunk&)>& each = {});

}  // namespace gtr::perform
