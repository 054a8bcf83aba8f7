#include "gtr/synth/guitar_synth.h"

#include <algorithm>
#include <cmath>

namespace gtr::synth {

namespace {

float next_noise(std::uint32_t& state) {
  // xorshift32: cheap, deterministic, allocation-free.
  state ^= state << 13;
  state ^= state >> 17;
  state ^= state << 5;
  return static_cast<float>(state) * (2.0f / 4294967295.0f) - 1.0f;
}

double midi_to_hz(int pitch) { return 440.0 * std::pow(2.0, (pitch - 69) / 12.0); }

}  // namespace

void StringVoice::prepare(double sample_rate, std::size_t max_delay_samples) {
  sample_rate_ = sample_rate;
  line_.assign(max_delay_samples + 2, 0.0f);
  active_ = false;
}

void StringVoice::pluck(double frequency_hz, float velocity, std::uint32_t& noise_state) {
  // The averaging filter adds half a sample of delay to the loop.
  double period = sample_rate_ / frequency_hz - 0.5;
  length_ = std::clamp<std::size_t>(static_cast<std::size_t>(std::lround(period)), 2, line_.size() - 1);
  for (std::size_t i = 0; i < length_; ++i) line_[i] = velocity * next_noise(noise_state);
  pos_ = 0;
  last_ = 0.0f;
  damping_ = 1.0f;
  active_ = true;
}

void StringVoice::damp() { damping_ = 0.9f; }

float StringVoice::tick() {
  if (!active_) return 0.0f;
  float current = line_[pos_];
  float out = current;
  line_[pos_] = loss_ * damping_ * 0.5f * (current + last_);
  last_ = current;
  if (++pos_ >= length_) pos_ = 0;
  return out;
}

GuitarSynth::GuitarSynth(SynthConfig config) : config_(config), noise_(config.seed ? config.seed : 1u) {
  // Longest period: an octave below the lowest open string of any sane tuning (about 20 Hz).
  const auto max_delay = static_cast<std::size_t>(config_.sample_rate / 20.0);
  for (StringVoice& v : voices_) v.prepare(config_.sample_rate, max_delay);
}

void GuitarSynth::handle(const SoundEvent& event) {
  if (event.string < 1 || event.string > kStrings) return;
  StringVoice& voice = voices_[static_cast<std::size_t>(event.string - 1)];
  switch (event.kind) {
    case SoundKind::kPluck: voice.pluck(midi_to_hz(event.pitch), event.velocity, noise_); break;
    case SoundKind::kMute:
      voice.pluck(midi_to_hz(event.pitch), event.velocity * 0.3f, noise_);
      voice.damp();
      break;
    case SoundKind::kDamp: voice.damp(); break;
  }
}

void GuitarSynth::process(float* out, std::size_t frames) {
  for (std::size_t i = 0; i < frames; ++i) {
    float sum = 0.0f;
    for (StringVoice& v : voices_) sum += v.tick();
    out[i] = config_.gain * sum;
  }
}

std::vector<float> render_offline(const std::vector<SoundEvent>& events, const SynthConfig& config,
                                  double tail_s) {
  GuitarSynth synth(config);
  double end_s = 0.0;
  for (const SoundEvent& e : events) end_s = std::max(end_s, e.time_s);
  const auto total = static_cast<std::size_t>(std::ceil((end_s + tail_s) * config.sample_rate));
  std::vector<float> out(total, 0.0f);
  std::size_t frame = 0, next = 0;
  while (frame < total) {
    // Apply every event due at this frame, then render up to the next event's frame.
    while (next < events.size() &&
           static_cast<std::size_t>(std::llround(events[next].time_s * config.sample_rate)) <= frame)
      synth.handle(events[next++]);
    std::size_t until = total;
    if (next < events.size())
      until = std::min(total, static_cast<std::size_t>(std::llround(events[next].time_s * config.sample_rate)));
    synth.process(out.data() + frame, until - frame);
    frame = until;
  }
  return out;
}

}  // namespace gtr::synth
