// A small Standard MIDI File writer: enough to make test files and to export a Score. Plain
// function, any thread.
#pragma once

#include <cstdint>
#include <vector>

#include "gtr/core/score.h"

namespace gtr::midi {

// Writes `score` as an SMF with one tempo: the first entry of score.tempo, or 120 bpm when empty.
// Format 0 when every note has track 0, else format 1 with max(track) + 1 track chunks (note.track
// k goes to chunk k, so reading the file back gives the same track numbers). Track 0 carries the
// tempo and, if set, the title as its Track Name; every track ends at score.length_s or its last note. Times are
// rounded to the nearest tick; a note keeps at least one tick so that its note-off cannot come before its note-on.
// Pitch, velocity (1..127) and channel (0..15) are clamped into range. Throws std::invalid_argument when
// ticks_per_quarter is not in 1..32767.
std::vector<std::uint8_t> write_smf(const Score& score, int ticks_per_quarter = 480);

}  // namespace gtr::midi
