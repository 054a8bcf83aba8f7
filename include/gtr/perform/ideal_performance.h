// The ideal performance: every planned note sounds exactly as planned, at its onset, on its string.
// A baseline kept for comparison, and the `render` path until the hands exist: it never misses.
#pragma once

#include <vector>

#include "gtr/core/score.h"
#include "gtr/core/sound_event.h"
#include "gtr/fingering/plan.h"

namespace gtr::perform {

// One pluck per note at its onset; the string is damped at the note's end unless it is plucked
// again first (one voice per string). Sorted by time.
std::vector<SoundEvent> ideal_performance(const Score& score, const fingering::Plan& plan, const Fretboard& board);

}  // namespace gtr::perform
