#include "gtr/perform/ideal_performance.h"

#include <algorithm>
#include <array>

namespace gtr::perform {

std::vector<SoundEvent> ideal_performance(const Score& score, const fingering::Plan& plan, const Fretboard& board) {
  struct Timed {
    SoundEvent event;
    std::size_t note;  // which note it belongs to
  };
  std::vector<Timed> timed;
  timed.reserve(score.notes.size() * 2);
  for (std::size_t i = 0; i < score.notes.size() && i < plan.notes.size(); ++i) {
    const Note& n = score.notes[i];
    const fingering::NoteFingering& f = plan.notes[i];
    SoundEvent pluck;
    pluck.time_s = n.onset_s;
    pluck.string = std::clamp(f.string, 1, kStrings);
    pluck.pitch = board.pitch(pluck.string, f.fret);
    pluck.velocity = static_cast<float>(std::clamp(n.velocity, 1, 127)) / 127.0f;
    pluck.kind = SoundKind::kPluck;
    SoundEvent damp = pluck;
    damp.time_s = n.onset_s + n.duration_s;
    damp.kind = SoundKind::kDamp;
    timed.push_back({pluck, i});
    timed.push_back({damp, i});
  }
  // At equal times a damp goes before a pluck, so a note ending as the next begins does not cut it.
  std::stable_sort(timed.begin(), timed.end(), [](const Timed& a, const Timed& b) {
    if (a.event.time_s != b.event.time_s) return a.event.time_s < b.event.time_s;
    return a.event.kind == SoundKind::kDamp && b.event.kind != SoundKind::kDamp;
  });
  // One voice per string: a damp only stops its own note, not a later pluck on the same string.
  std::array<std::size_t, kStrings + 1> ringing{};
  ringing.fill(SIZE_MAX);
  std::vector<SoundEvent> events;
  events.reserve(timed.size());
  for (const Timed& t : timed) {
    auto s = static_cast<std::size_t>(t.event.string);
    if (t.event.kind == SoundKind::kPluck) {
      ringing[s] = t.note;
    } else {
      if (ringing[s] != t.note) continue;
      ringing[s] = SIZE_MAX;
    }
    events.push_back(t.event);
  }
  return events;
}

}  // namespace gtr::perform
