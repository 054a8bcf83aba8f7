// Writers for fingered scores: ASCII tablature for people, and the CSV contract for tools.
// Input: a Score whose notes carry string, fret and finger (see gtr::Note).
#pragma once

#include <ostream>

#include "gtr/core/guitar.h"
#include "gtr/core/score.h"

namespace gtr::tabs {

struct AsciiTabOptions {
  int width = 80;                       // wrap systems at this many columns
  bool left_fingers = true;             // rows of left-hand finger numbers under the staff (as ClassTab)
  const char* right_fingers = nullptr;  // per note p/i/m/a letters to print above the staff, or null
  // Bar lines: with a time signature (these two, else the score's Score::time_signature) and a
  // tempo (`bpm`, else the score's first tempo) a '|' is drawn before the first event of every
  // bar, and the header says "Time: 3/4". beats_per_bar 0 = the score's; -1 = no bars.
  int beats_per_bar = 0;
  int beat_type = 4;
  double bpm = 0.0;
  bool header = true;  // a "Tuning:" line, and the finger legend when fingers are written
};

// Six lines per system, string 1 (e) on top, labelled with the tuning's note letters; notes that
// sound together share a column. The distance between events follows their time (one column per
// 0.06 s, the reader's spacing rule, at least the width of the frets and at most 10 columns), so
// read_ascii_tab gives back the notes, their strings, frets and fingers, and roughly their onsets.
// Fingers are written as ClassTab does: one row per fretted note under the staff, top row =
// highest string, each digit under its note.
void write_ascii_tab(std::ostream& out, const Score& score, const Tuning& tuning, const AsciiTabOptions& options = {});

// `onset_s,pitch,string,fret,finger`, one row per note in score order (onset, then pitch from high
// to low); onsets with six decimals. The header and columns are a contract: do not change them.
void write_csv(std::ostream& out, const Score& score);

}  // namespace gtr::tabs
