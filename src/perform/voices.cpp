#include "voices.h"

#include <algorithm>
#include <array>
#include <cstdint>
#include <limits>

#include "gtr/core/guitar.h"

namespace gtr::perform {

std::vector<SoundEvent> schedule_voices(const std::vector<Sound>& sounds) {
  VoiceStream voices;  // all at once: the stream with every sound known
  for (const Sound& s : sounds) voices.add(s);
  std::vector<SoundEvent> events;
  events.reserve(sounds.size() * 2);
  voices.take_before(std::numeric_limits<double>::infinity(), events);
  return events;
}

void VoiceStream::add(const Sound& sound) {
  SoundEvent start = sound.start;
  start.string = std::clamp(start.string, 1, kStrings);
  SoundEvent damp = start;
  damp.time_s = std::max(sound.end_s, start.time_s);
  damp.kind = SoundKind::kDamp;
  pending_.push_back({start, sounds_});
  pending_.push_back({damp, sounds_});
  ++sounds_;
}

void VoiceStream::take_before(double t_s, std::vector<SoundEvent>& out) {
  // schedule_voices' order (time, damps first at a tie, then as added), over what is pending.
  std::stable_sort(pending_.begin(), pending_.end(), [](const Timed& a, const Timed& b) {
    if (a.event.time_s != b.event.time_s) return a.event.time_s < b.event.time_s;
    return a.event.kind == SoundKind::kDamp && b.event.kind != SoundKind::kDamp;
  });
  std::size_t k = 0;
  for (; k < pending_.size() && pending_[k].event.time_s < t_s; ++k) {
    const Timed& t = pending_[k];
    auto s = static_cast<std::size_t>(t.event.string);
    if (t.event.kind != SoundKind::kDamp) {
      ringing_[s] = t.owner;
    } else {
      if (ringing_[s] != t.owner) continue;  // the string was plucked again: that note ends it
      ringing_[s] = SIZE_MAX;
    }
    out.push_back(t.event);
  }
  pending_.erase(pending_.begin(), pending_.begin() + static_cast<std::ptrdiff_t>(k));
}

}  // namespace gtr::perform
