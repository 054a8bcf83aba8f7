// The fingering plan: for every note of a Score, where and with what it is played.
// Plain data; `notes[i]` belongs to `score.notes[i]`.
#pragma once

#include <string>
#include <vector>

#include "gtr/core/guitar.h"
#include "gtr/core/score.h"

namespace gtr::fingering {

enum class PluckFinger : char { kThumb = 'p', kIndex = 'i', kMiddle = 'm', kRing = 'a' };

// Why the optimiser found no playable way for a note's chord (its least bad fingering is kept,
// and the plan warns): the chord's stopped notes span more than the hand stretches, need more
// fingers than four, or the chord has more notes than free strings (a string doubled).
enum class Unplayable : char { kNone, kSpan, kFingers, kStrings };
const char* to_string(Unplayable u);  // "" for kNone

struct NoteFingering {
  int string = 1;                             // 1 (high E) .. 6 (low E)
  int fret = 0;                               // 0 = open, counted from the capo
  int finger = 0;                             // left hand: 0 open string, 1 index .. 4 little
  int hand_position = 1;                      // fret under the index finger when this note sounds
  bool barre = false;                         // the index lies across several strings at this note's fret
  PluckFinger pluck = PluckFinger::kIndex;    // right hand
  double cost = 0.0;                          // the optimiser's cost share of this note (0 for baselines)
  Unplayable unplayable = Unplayable::kNone;  // its chord as the optimiser found it (window, global)
};

// Who made a plan: one of the planners (plan_with, planner.h), the file's own fingering ("given"),
// or nobody yet (a Plan built by hand).
enum class Method : char { kNone, kLowest, kWindow, kGlobal, kLive, kGiven };
// "lowest", "window", "global", "live", "given"; "" for kNone (the name the report and `tab
// --json` print, and the CLI's --fingering takes).
const char* to_string(Method m);

struct Plan {
  std::vector<NoteFingering> notes;   // parallel to Score::notes
  std::vector<std::string> warnings;  // e.g. a chord no hand can hold, with its notes and time
  Method method = Method::kNone;
};

// Indices of the notes that sound together (same onset within `tolerance_s`), in score order.
std::vector<std::vector<std::size_t>> group_events(const Score& score, double tolerance_s = 1e-4);

// The warning for a chord (`event`: its notes' indices, onset order) the optimiser found no playable
// way for: "C4+E4 at 1.234 s: <to_string(why)>".
std::string unplayable_warning(const Score& score, const std::vector<std::size_t>& event, Unplayable why);
// Those warnings for every chord of `plan` whose notes are marked unplayable (events grouped by
// `chord_tolerance_s`, as the optimiser grouped them), in onset order: what the window and global
// modes warn, rebuilt from the notes (perform::rehearse: a take mixed from two plans).
std::vector<std::string> unplayable_warnings(const Score& score, const Plan& plan, double chord_tolerance_s);

}  // namespace gtr::fingering
