// What a guitar cannot do with a score, made playable with a warning each: notes of zero length,
// notes held far past what a plucked string sounds, the same pitch twice at once, more notes at
// once than six strings, and a tempo map that changes at every tick. Main thread only.
#pragma once

#include "gtr/core/guitar.h"
#include "gtr/core/score.h"

namespace gtr::app {

struct ScoreLimits {
  double min_duration_s = 0.05;        // a zero-length note becomes a pluck this long
  double max_duration_s = 30.0;        // a nylon string is inaudible long before this
  double simultaneous_s = 1e-3;        // onsets closer than this are one chord
  int max_notes_at_once = 6;           // one per string
  double tempo_changes_per_s = 100.0;  // above this the tempo map is called pathological
};

// Changes `score` in place and appends one warning line per kind of change (with a count and the
// first place it happened) to score.warnings. Notes stay sorted. `board` decides which notes of a
// chord over six strings one hand can hold.
void make_playable(Score& score, const Fretboard& board, const ScoreLimits& limits = {});

}  // namespace gtr::app
