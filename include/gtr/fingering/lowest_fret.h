// The lowest-fret rule: the baseline TuxGuitar and MuseScore use, kept for comparison
// (`--fingering lowest`). Per chord, from the highest pitch down, each note takes the free string
// with the lowest fret. Left fingers follow one finger per fret from the chord's lowest fretted note.
#pragma once

#include "gtr/fingering/plan.h"

namespace gtr::fingering {

Plan plan_lowest_fret(const Score& score, const Fretboard& board);

}  // namespace gtr::fingering
