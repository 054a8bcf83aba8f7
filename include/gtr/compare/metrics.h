// Note-level scores with mir_eval's conventions (mir_eval.transcription): a reference note and an
// estimated note match when their onsets are within `onset_tolerance_s`, their pitches within
// `pitch_tolerance_cents` and, when offsets count, their offsets within
// max(offset_min_tolerance_s, offset_ratio * reference duration); then a maximum one-to-one
// matching is taken (a bipartite matching, as mir_eval does), and
// precision = matches / estimated, recall = matches / reference, F1 their harmonic mean.
// Plain functions, any thread.
#pragma once

#include <cstddef>
#include <utility>
#include <vector>

namespace gtr::compare {

struct TimedPitch {
  double onset_s = 0.0;
  double offset_s = 0.0;
  double pitch = 60.0;  // MIDI number, may be fractional
};

struct MatchOptions {
  double onset_tolerance_s = 0.05;
  double pitch_tolerance_cents = 50.0;
  bool use_offsets = false;
  double offset_ratio = 0.2;
  double offset_min_tolerance_s = 0.05;
};

struct Scores {
  double precision = 0.0, recall = 0.0, f1 = 0.0;
  std::size_t matched = 0, reference_notes = 0, estimated_notes = 0;
};

// Pairs (reference index, estimated index) of a maximum matching.
std::vector<std::pair<std::size_t, std::size_t>> match_notes(const std::vector<TimedPitch>& reference,
                                                             const std::vector<TimedPitch>& estimated,
                                                             const MatchOptions& options = {});

Scores make_scores(std::size_t matched, std::size_t reference_notes, std::size_t estimated_notes);

}  // namespace gtr::compare
