// Private: the plucking-hand rule shared by the planners and LiveFingerer.
#pragma once

#include <array>

#include "gtr/fingering/plan.h"

namespace gtr::fingering::detail {

class RightHand {
 public:
  // A single note on `string` (1..6).
  PluckFinger single(int string);
  // A chord: strings[k] of its notes (any order); writes one finger per note into out[k].
  void chord(const int* strings, int n, PluckFinger* out);
  void reset() { last_ = PluckFinger::kThumb; }

 private:
  PluckFinger last_ = PluckFinger::kThumb;  // the treble finger that plucked last (p = none yet)
};

}  // namespace gtr::fingering::detail
