// The report of a performance: JSON for tools (`--report FILE.json`) and a one-screen text summary
// for people (always on stderr).
#pragma once

#include <ostream>
#include <string>

#include "gtr/perform/performance.h"

namespace gtr::perform {

// One entry per input note: onset_s, pitch, string, fret, finger (the plan), status, sounded_pitch,
// sounded_onset_s (null when nothing sounded), fingertip_error_mm, cause (null for hits),
// cannot_play (null, or why a missed note is one the model cannot play as written: perform::
// cannot_play); then a summary (precision, recall, f1, counts, cannot_play: how many such misses)
// and the list of misses.
std::string report_json(const Score& score, const fingering::Plan& plan, const Performance& performance);

// A line counting the misses the model cannot play as written, by reason; at most `max_misses`
// misses are listed, then a count.
void print_summary(std::ostream& out, const Score& score, const fingering::Plan& plan, const Performance& performance,
                   std::size_t max_misses = 12);

}  // namespace gtr::perform
