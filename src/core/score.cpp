#include "gtr/core/score.h"

#include <algorithm>

namespace gtr {

void sort_notes(Score& score) {
  std::stable_sort(score.notes.begin(), score.notes.end(), [](const Note& a, const Note& b) {
    if (a.onset_s != b.onset_s) return a.onset_s < b.onset_s;
    return a.pitch > b.pitch;
  });
}

void update_length(Score& score) {
  for (const Note& n : score.notes) score.length_s = std::max(score.length_s, n.onset_s + n.duration_s);
}

void scale_tempo(Score& score, double factor) {
  if (!(factor > 0.0)) return;
  for (Note& n : score.notes) {
    n.onset_s /= factor;
    n.duration_s /= factor;
  }
  for (TempoChange& t : score.tempo) {
    t.time_s /= factor;
    t.bpm *= factor;
  }
  score.length_s /= factor;
}

}  // namespace gtr
