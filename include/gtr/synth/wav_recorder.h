// What a live performance played, as a WAV file: a second synth fed the same events as the stream
// (GuitarSynth is deterministic, so the samples are those the stream rendered; an event that raced
// the audio callback sounds up to one buffer later in the stream than in the file). Rendered up to
// the stream's clock and written as it goes (24-bit mono), to a temporary name with the header kept
// valid, so whatever ends the performance (Ctrl-C, a dead JACK server) leaves the recording so far;
// finish() renames it into place. One thread (the performer's in `guitarist live`).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "gtr/core/sound_event.h"
#include "gtr/synth/guitar_synth.h"

typedef struct sf_private_tag SNDFILE;

namespace gtr::synth {

class WavRecorder {
 public:
  // Creates the temporary beside `path` (registered for the signal handler). InputError naming
  // `path` when it cannot.
  WavRecorder(const std::string& path, const SynthConfig& config);
  ~WavRecorder();  // without finish(): the temporary is removed
  WavRecorder(const WavRecorder&) = delete;
  WavRecorder& operator=(const WavRecorder&) = delete;

  // An event handed to the stream (time order, as the stream takes them), not yet rendered here.
  void add(const SoundEvent& e) { pending_.push_back(e); }
  // Renders and writes up to `frame` of the stream clock.
  void advance_to(std::uint64_t frame);
  // Closes the file and renames it onto the path.
  void finish();
  std::uint64_t frames() const { return frames_; }

 private:
  std::string path_, temp_;
  GuitarSynth synth_;
  std::vector<float> block_;
  std::vector<SoundEvent> pending_;
  SNDFILE* file_ = nullptr;
  std::uint64_t frames_ = 0;
};

}  // namespace gtr::synth
