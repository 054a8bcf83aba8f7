#include "gtr/synth/stream_engine.h"

#include <algorithm>
#include <span>

#include "gtr/core/uncancellable.h"

namespace gtr::synth {

StreamEngine::StreamEngine(SynthConfig config, StreamOptions options)
    : options_(options),
      rate_(std::clamp(config.sample_rate, 8000.0, 192000.0)),
      synth_(config),
      queue_(std::max<std::size_t>(2, options.queue_capacity)),
      due_(std::max<std::size_t>(1, options.max_events_per_block)),
      mono_(std::max<std::size_t>(1, options.max_block_frames)) {
  options_.channels = std::max(1u, options_.channels);
}

void StreamEngine::render(float* mono, std::size_t frames) noexcept {
  const std::uint64_t start = synth_.frame(), end = start + frames;
  std::size_t n = 0;
  std::uint64_t late = 0;
  while (n < due_.size()) {
    if (!has_held_) {
      if (!queue_.pop(held_)) break;
      has_held_ = true;
    }
    const std::uint64_t at = synth_.frame_of(held_);
    if (at >= end) break;  // for a later block
    late += at < start ? 1 : 0;
    due_[n++] = held_;
    has_held_ = false;
  }
  synth_.render(mono, frames, std::span<const SoundEvent>(due_.data(), n));
  if (late) late_.fetch_add(late, std::memory_order_relaxed);
  frames_.store(synth_.frame(), std::memory_order_release);
}

void StreamEngine::render_interleaved(float* out, std::size_t frames) noexcept {
  const unsigned ch = options_.channels;
  if (ch == 1) {
    render(out, frames);
    return;
  }
  while (frames > 0) {
    const std::size_t n = std::min(frames, mono_.size());
    render(mono_.data(), n);
    for (std::size_t i = 0; i < n; ++i)
      for (unsigned c = 0; c < ch; ++c) out[i * ch + c] = mono_[i];
    out += n * ch;
    frames -= n;
  }
}

namespace {

// Runs with cancellation deferred (gtr/core/uncancellable.h), so it may have any frame.
[[gnu::noinline]] void render_deferred(StreamEngine* engine, float* output, unsigned int frames) noexcept {
  engine->render_interleaved(output, frames);
}

}  // namespace

int rtaudio_render_callback(void* output, void* /*input*/, unsigned int frames, double /*stream_time_s*/,
                            unsigned int /*status*/, void* user_data) {
  // An underflow (status) is the device's business; the synth keeps its own clock.
  // JACK cancels this thread asynchronously when the stream stops: never inside the render; this
  // frame has no exception table (tests/synth, StreamEngineDeathTest, cancels it around empty blocks).
  call_uncancellable(&render_deferred, static_cast<StreamEngine*>(user_data), static_cast<float*>(output), frames);
  return 0;
}

}  // namespace gtr::synth
