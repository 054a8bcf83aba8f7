// Private: the plucking-hand rule shared by the planners and LiveFingerer.
#pragma once

#include <array>
#include <optional>
#include <vector>

#include "gtr/fingering/plan.h"

namespace gtr::fingering::detail {

class RightHand {
 public:
  // A treble note goes to its string's home finger, or to the other of i and m when the home finger
  // plucked the treble note just before within this long (alternation: a run of quick notes on one
  // string is not plucked by one finger). Slower, the home finger takes it again: a finger off its
  // home string has to reach for it. ClassTab MIDI misses without avrv356p (ik_perform_sweep
  // --rehearse 3): 525 alternating always, 502 never, 504 within 0.15 or 0.25 s, 510 within 0.4 s.
  static constexpr double kAlternateWithinS = 0.25;
  // A single note on `string` (1..6) at `onset_s` (unknown: alternate whatever the time).
  PluckFinger single(int string, std::optional<double> onset_s = std::nullopt);
  // A chord: strings[k] of its notes (any order); writes one finger per note into out[k].
  void chord(const int* strings, int n, PluckFinger* out, std::optional<double> onset_s = std::nullopt);
  void reset() { last_ = PluckFinger::kThumb; }

 private:
  PluckFinger last_ = PluckFinger::kThumb;  // the treble finger that plucked last (p = none yet)
  double last_s_ = -1e300;                  // ... and when
};

// assign_right_hand with the score's events already grouped (group_events at the same tolerance).
void assign_right_hand(const Score& score, Plan& plan, const std::vector<std::vector<std::size_t>>& events);

}  // namespace gtr::fingering::detail
