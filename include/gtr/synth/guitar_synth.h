// The guitar's strings: six Karplus-Strong voices, one per string as on a real guitar, driven by
// SoundEvents. Offline rendering and the real-time stream share this class, so both give the same
// samples for the same events.
//
// Threads: construct and configure on any thread; after that, `handle` and `process` are called
// from one thread only (the audio thread when streaming). Neither allocates, locks, prints or throws.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "gtr/core/guitar.h"
#include "gtr/core/sound_event.h"

namespace gtr::synth {

struct SynthConfig {
  double sample_rate = 48000.0;
  std::uint32_t seed = 0x9e3779b9u;  // noise seed of the plucks: same events, same samples
  float gain = 0.25f;                // master gain, leaves headroom for a six-string chord
};

// One string: a delay line with a two-point averaging loss filter (plain Karplus-Strong).
class StringVoice {
 public:
  void prepare(double sample_rate, std::size_t max_delay_samples);
  void pluck(double frequency_hz, float velocity, std::uint32_t& noise_state);
  void damp();
  float tick();
  bool active() const { return active_; }

 private:
  std::vector<float> line_;
  std::size_t length_ = 0, pos_ = 0;
  float loss_ = 0.996f;
  float damping_ = 1.0f;  // multiplies the loop gain; < 1 after damp()
  float last_ = 0.0f;
  double sample_rate_ = 48000.0;
  bool active_ = false;
};

class GuitarSynth {
 public:
  explicit GuitarSynth(SynthConfig config = {});

  // Applies one event now (its time_s is ignored here; callers schedule).
  void handle(const SoundEvent& event);
  // Adds `frames` mono samples into out (overwrites).
  void process(float* out, std::size_t frames);

  const SynthConfig& config() const { return config_; }

 private:
  SynthConfig config_;
  std::array<StringVoice, kStrings> voices_;
  std::uint32_t noise_ = 0;
};

// Renders the events (sorted by time) to mono samples, `tail_s` seconds past the last event.
std::vector<float> render_offline(const std::vector<SoundEvent>& events, const SynthConfig& config,
                                  double tail_s = 2.0);

}  // namespace gtr::synth
