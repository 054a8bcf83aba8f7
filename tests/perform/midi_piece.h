// A MIDI file read as `guitarist` reads it for the hands: notes out of the guitar's range moved by
// octaves (the default --out-of-range transpose).
#pragma once

#include <filesystem>

#include "gtr/core/guitar.h"
#include "gtr/midi/smf_reader.h"

namespace gtr::test {

inline Score midi_piece(const std::filesystem::path& file, const Fretboard& board) {
  Score score = midi::read_smf_file(file.string());
  fit_to_range(score, board, OutOfRange::kTranspose, file.filename().string());
  return score;
}

}  // namespace gtr::test
