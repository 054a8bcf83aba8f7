// The real-time side of the synth without any device: a GuitarSynth fed through a lock-free SPSC
// queue of SoundEvents, rendered block by block by the audio callback with every event at its own
// frame (sample-accurate), through the same GuitarSynth::render the offline path uses, so both give
// bit-identical samples for the same events.
//
// Threads:
//   - construct on any thread (all allocation happens here);
//   - `push`: exactly one producer thread (the performer / MIDI thread). Events must be pushed in
//     time order, ahead of their time on the stream clock (time_s() + latency); one pushed late is
//     applied at the start of the next block and counted in late_events();
//   - `render` / `render_interleaved` / `rtaudio_render_callback`: the audio thread only. They never
//     allocate, lock, print or throw;
//   - `frames_rendered`, `time_s`, `late_events`: any thread.
#pragma once

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "gtr/core/sound_event.h"
#include "gtr/core/spsc_queue.h"
#include "gtr/synth/guitar_synth.h"

namespace gtr::synth {

struct StreamOptions {
  std::size_t queue_capacity = 8192;       // events in flight between the producer and the callback
  std::size_t max_events_per_block = 512;  // events applied in one block; more wait a block (late)
  unsigned channels = 1;                   // interleaved output channels (the mono synth on each)
  std::size_t max_block_frames = 8192;     // longest callback block rendered in one piece
};

class StreamEngine {
 public:
  explicit StreamEngine(SynthConfig config, StreamOptions options = {});

  // Producer thread. False when the queue is full (the event is not stored).
  bool push(const SoundEvent& event) noexcept { return queue_.push(event); }

  // Audio thread. Renders `frames` mono samples (overwrites `mono`).
  void render(float* mono, std::size_t frames) noexcept;
  // Audio thread. Renders `frames` frames of `options.channels` interleaved channels.
  void render_interleaved(float* out, std::size_t frames) noexcept;

  std::uint64_t frames_rendered() const noexcept { return frames_.load(std::memory_order_acquire); }
  double time_s() const noexcept { return static_cast<double>(frames_rendered()) / rate_; }
  std::uint64_t late_events() const noexcept { return late_.load(std::memory_order_relaxed); }
  double sample_rate() const noexcept { return rate_; }
  unsigned channels() const noexcept { return options_.channels; }

 private:
  StreamOptions options_;
  double rate_;
  GuitarSynth synth_;
  SpscQueue<SoundEvent> queue_;
  std::vector<SoundEvent> due_;  // events of the current block (audio thread)
  std::vector<float> mono_;      // scratch of render_interleaved (audio thread)
  SoundEvent held_{};            // popped but due in a later block
  bool has_held_ = false;
  std::atomic<std::uint64_t> frames_{0};
  std::atomic<std::uint64_t> late_{0};
};

// The audio callback with RtAudio's signature (RtAudioCallback; status is RtAudioStreamStatus):
// `user_data` is a StreamEngine*, `output` float32 interleaved with engine->channels() channels.
// Returns 0 (keep running). Declared here, without RtAudio, so tests drive it with no device.
// Never throws, but not noexcept: the render runs with thread cancellation deferred (JACK cancels
// its process thread asynchronously, see gtr/core/uncancellable.h) and a cancel requested meanwhile
// unwinds out through this function once it is done; its own frame, which runs asynchronously
// cancellable, has no exception table (gtr/core/uncancellable.h).
int rtaudio_render_callback(void* output, void* input, unsigned int frames, double stream_time_s, unsigned int status,
                            void* user_data);

}  // namespace gtr::synth
