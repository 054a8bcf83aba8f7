// One voice per string: turns sounds (a pluck and the time the player means it to stop) into the
// synth's event list, dropping the damp of a note whose string was plucked again before it ended.
#pragma once

#include <vector>

#include "gtr/core/sound_event.h"

namespace gtr::perform {

struct Sound {
  SoundEvent start;  // kPluck or kMute
  double end_s;      // when it is damped, if nothing plucks the string first
};

// Sorted by time; at equal times a damp comes before a pluck, so a note ending as the next begins
// does not cut it.
std::vector<SoundEvent> schedule_voices(const std::vector<Sound>& sounds);

}  // namespace gtr::perform
