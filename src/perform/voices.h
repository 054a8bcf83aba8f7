// One voice per string: turns sounds (a pluck and the time the player means it to stop) into the
// synth's event list, dropping the damp of a note whose string was plucked again before it ended.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "gtr/core/sound_event.h"
#include "gtr/perform/performance.h"

namespace gtr::perform {

struct Sound {
  SoundEvent start;             // kPluck or kMute
  double end_s;                 // when it is damped, if nothing plucks the string first
  std::size_t note = SIZE_MAX;  // the score note the stroke was for (SIZE_MAX: none)
};

// Sorted by time; at equal times a damp comes before a pluck, so a note ending as the next begins
// does not cut it.
std::vector<SoundEvent> schedule_voices(const std::vector<Sound>& sounds);

// The same a stretch at a time (PerformanceStream): sounds are added as they are known, and the
// events before a time every sound before it is known by are handed out, in schedule_voices' order.
class VoiceStream {
 public:
  void add(const Sound& sound);
  // Appends the events before `t_s` (all of them when t_s is +inf).
  void take_before(double t_s, std::vector<SoundEvent>& out);

 private:
  struct Timed {
    SoundEvent event;
    std::size_t owner;
  };
  std::vector<Timed> pending_;
  std::size_t sounds_ = 0;
  std::array<std::size_t, 7> ringing_{SIZE_MAX, SIZE_MAX, SIZE_MAX, SIZE_MAX, SIZE_MAX, SIZE_MAX, SIZE_MAX};
};

// perform(), also handing over what sounded before the voices were scheduled (Performance::events
// is filled as perform() fills it).
Performance perform_sounds(const Score& score, const fingering::Plan& plan, const ik::Motion& motion,
                           const Fretboard& board, const PerformOptions& options, std::vector<Sound>& sounds);

}  // namespace gtr::perform
