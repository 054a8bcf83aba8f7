#include "voices.h"

#include <algorithm>
#include <array>
#include <cstdint>

#include "gtr/core/guitar.h"

namespace gtr::perform {

std::vector<SoundEvent> schedule_voices(const std::vector<Sound>& sounds) {
  struct Timed {
    SoundEvent event;
    std::size_t owner;  // index of the sound it belongs to
  };
  std::vector<Timed> timed;
  timed.reserve(sounds.size() * 2);
  for (std::size_t i = 0; i < sounds.size(); ++i) {
    SoundEvent start = sounds[i].start;
    start.string = std::clamp(start.string, 1, kStrings);
    SoundEvent damp = start;
    damp.time_s = std::max(sounds[i].end_s, start.time_s);
    damp.kind = SoundKind::kDamp;
    timed.push_back({start, i});
    timed.push_back({damp, i});
  }
  std::stable_sort(timed.begin(), timed.end(), [](const Timed& a, const Timed& b) {
    if (a.event.time_s != b.event.time_s) return a.event.time_s < b.event.time_s;
    return a.event.kind == SoundKind::kDamp && b.event.kind != SoundKind::kDamp;
  });
  std::array<std::size_t, kStrings + 1> ringing{};
  ringing.fill(SIZE_MAX);
  std::vector<SoundEvent> events;
  events.reserve(timed.size());
  for (const Timed& t : timed) {
    auto s = static_cast<std::size_t>(t.event.string);
    if (t.event.kind != SoundKind::kDamp) {
      ringing[s] = t.owner;
    } else {
      if (ringing[s] != t.owner) continue;  // the string was plucked again: that note ends it
      ringing[s] = SIZE_MAX;
    }
    events.push_back(t.event);
  }
  return events;
}

}  // namespace gtr::perform
