// Writers for fingered scores: ASCII tablature for people, and the CSV contract for tools.
// Input: a Score whose notes carry string, fret and finger (see gtr::Note).
#pragma once

#include <ostream>

#include "gtr/core/guitar.h"
#include "gtr/core/score.h"

namespace gtr::tabs {

struct AsciiTabOptions {
  int width = 80;                // wrap systems at this many columns
  bool left_fingers = true;      // a row of left-hand finger numbers under the staff (as ClassTab)
  const char* right_fingers = nullptr;  // per note p/i/m/a letters to print above the staff, or null
};

// Six lines per system, string 1 (e) on top, labelled with the tuning's note letters; notes that
// sound together share a column.
void write_ascii_tab(std::ostream& out, const Score& score, const Tuning& tuning, const AsciiTabOptions& options = {});

// `onset_s,pitch,string,fret,finger`, one row per note in score order (onset, then pitch from high
// to low); onsets with six decimals. The header and columns are a contract: do not change them.
void write_csv(std::ostream& out, const Score& score);

}  // namespace gtr::tabs
