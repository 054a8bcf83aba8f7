#include "gtr/perform/ideal_performance.h"

#include <algorithm>

#include "voices.h"

namespace gtr::perform {

std::vector<SoundEvent> ideal_performance(const Score& score, const fingering::Plan& plan, const Fretboard& board) {
  std::vector<Sound> sounds;
  sounds.reserve(score.notes.size());
  for (std::size_t i = 0; i < score.notes.size() && i < plan.notes.size(); ++i) {
    const Note& n = score.notes[i];
    SoundEvent pluck;
    pluck.time_s = n.onset_s;
    pluck.string = std::clamp(plan.notes[i].string, 1, kStrings);
    pluck.pitch = board.pitch(pluck.string, plan.notes[i].fret);
    pluck.velocity = static_cast<float>(std::clamp(n.velocity, 1, 127)) / 127.0f;
    sounds.push_back({pluck, n.onset_s + n.duration_s});
  }
  return schedule_voices(sounds);
}

}  // namespace gtr::perform
