#include "gtr/fingering/lowest_fret.h"

#include <algorithm>
#include <array>
#include <cstdio>

namespace gtr::fingering {

Plan plan_lowest_fret(const Score& score, const Fretboard& board) {
  Plan plan;
  plan.method = Method::kLowest;
  plan.notes.resize(score.notes.size());
  for (const auto& event : group_events(score)) {
    // Highest pitch first: the score order within an event already is.
    std::array<bool, kStrings + 1> used{};
    for (std::size_t idx : event) {
      const Note& n = score.notes[idx];
      NoteFingering& f = plan.notes[idx];
      const auto cands = board.candidates(n.pitch);
      const StringFret* best = nullptr;
      for (const StringFret& c : cands)
        if (!used[static_cast<std::size_t>(c.string)] && (!best || c.fret < best->fret)) best = &c;
      if (!best && !cands.empty()) {
        best = &*std::min_element(cands.begin(), cands.end(),
                                  [](const StringFret& a, const StringFret& b) { return a.fret < b.fret; });
        char msg[160];
        std::snprintf(msg, sizeof msg, "%s at %.3f s: no free string left in its chord; doubled on string %d",
                      note_name(n.pitch).c_str(), n.onset_s, best->string);
        plan.warnings.emplace_back(msg);
      }
      if (!best) {  // the score was not fitted to the range; keep something playable-looking
        f = {};
        continue;
      }
      used[static_cast<std::size_t>(best->string)] = true;
      f.string = best->string;
      f.fret = best->fret;
    }
    int lowest_fretted = 0;
    for (std::size_t idx : event)
      if (plan.notes[idx].fret > 0 && (lowest_fretted == 0 || plan.notes[idx].fret < lowest_fretted))
        lowest_fretted = plan.notes[idx].fret;
    for (std::size_t idx : event) {
      NoteFingering& f = plan.notes[idx];
      f.hand_position = std::max(1, lowest_fretted);
      f.finger = f.fret == 0 ? 0 : std::clamp(f.fret - f.hand_position + 1, 1, 4);
      f.pluck = f.string >= 4 ? PluckFinger::kThumb : PluckFinger::kIndex;
    }
  }
  return plan;
}

}  // namespace gtr::fingering
