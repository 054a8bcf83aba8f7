// What the strings are told to do: the plain events the performance stage hands to the synth.
// Small and trivially copyable, so they can cross a lock-free queue to the audio thread.
#pragma once

#include <cstdint>

namespace gtr {

enum class SoundKind : std::uint8_t {
  kPluck,  // the string is plucked and rings at `pitch`
  kDamp,   // the ringing string is stopped (a finger lands on it or the fretting finger lifts)
  kMute,   // the string is plucked while a finger touches it without pressing: a dead thud
};

struct SoundEvent {
  double time_s = 0.0;
  int string = 1;         // 1..6
  int pitch = 64;         // MIDI number the string sounds (for kPluck / kMute)
  float velocity = 0.6f;  // 0..1
  SoundKind kind = SoundKind::kPluck;
};

}  // namespace gtr
