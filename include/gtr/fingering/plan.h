// The fingering plan: for every note of a Score, where and with what it is played.
// Plain data; `notes[i]` belongs to `score.notes[i]`.
#pragma once

#include <string>
#include <vector>

#include "gtr/core/guitar.h"
#include "gtr/core/score.h"

namespace gtr::fingering {

enum class PluckFinger : char { kThumb = 'p', kIndex = 'i', kMiddle = 'm', kRing = 'a' };

struct NoteFingering {
  int string = 1;           // 1 (high E) .. 6 (low E)
  int fret = 0;             // 0 = open, counted from the capo
  int finger = 0;           // left hand: 0 open string, 1 index .. 4 little
  int hand_position = 1;    // fret under the index finger when this note sounds
  bool barre = false;       // the index lies across several strings at this note's fret
  PluckFinger pluck = PluckFinger::kIndex;  // right hand
  double cost = 0.0;        // the optimiser's cost share of this note (0 for baselines)
};

struct Plan {
  std::vector<NoteFingering> notes;   // parallel to Score::notes
  std::vector<std::string> warnings;  // e.g. a chord no hand can hold, with its notes and time
  std::string method;                 // "lowest", "window", "global", "live"
};

// Indices of the notes that sound together (same onset within `tolerance_s`), in score order.
std::vector<std::vector<std::size_t>> group_events(const Score& score, double tolerance_s = 1e-4);

}  // namespace gtr::fingering
