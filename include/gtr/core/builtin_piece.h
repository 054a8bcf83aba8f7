// The piece the program plays when given no file: the anonymous "Romance" (Spanish Romance,
// public domain), first sixteen bars, encoded by hand for this project. Pitches only, so the
// fingering optimiser has the whole job.
#pragma once

#include "gtr/core/score.h"

namespace gtr {

Score builtin_romance();

}  // namespace gtr
