// The built-in piece played `times` times with a second's rest between: a long piece whose windows
// and seams (perform::PerformanceStream) include the rest and the start again. Shared by the ik and
// perform tests.
#pragma once

#include "gtr/core/builtin_piece.h"
#include "gtr/core/score.h"

namespace gtr::test {

inline Score repeated_romance(int times) {
  Score score;
  const Score one = builtin_romance();
  for (int k = 0; k < times; ++k)
    for (Note n : one.notes) n.onset_s += k * (one.length_s + 1.0), score.notes.push_back(n);
  sort_notes(score);
  update_length(score);
  return score;
}

}  // namespace gtr::test
