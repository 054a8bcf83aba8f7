#include "gtr/fingering/plan.h"

#include <cmath>

namespace gtr::fingering {

std::vector<std::vector<std::size_t>> group_events(const Score& score, double tolerance_s) {
  std::vector<std::vector<std::size_t>> events;
  for (std::size_t i = 0; i < score.notes.size(); ++i) {
    if (events.empty() || std::abs(score.notes[i].onset_s - score.notes[events.back().front()].onset_s) > tolerance_s)
      events.emplace_back();
    events.back().push_back(i);
  }
  return events;
}

}  // namespace gtr::fingering
