// The real-time output: a StreamEngine played through an RtAudio output stream (JACK, PulseAudio,
// ALSA or RtAudio's dummy API). Built only when GTR_WITH_AUDIO is on (target gtr::synth_audio).
//
// Threads:
//   - the constructor, start(), stop(), the destructor and list_output_devices(): the main (app)
//     thread. They may allocate and throw: gtr::InputError for a bad --audio-api / device choice,
//     std::runtime_error when the audio system refuses (message from RtAudio);
//   - push(): exactly one producer thread (the performer), events in time order on time_s()'s clock;
//   - the RtAudio callback (rtaudio_render_callback in stream_engine.h) runs on RtAudio's audio
//     thread and only renders: it never allocates, locks, prints or throws;
//   - time_s(), late_events(), server_gone(): any thread.
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "gtr/core/sound_event.h"
#include "gtr/synth/guitar_synth.h"

namespace gtr::synth {

struct AudioOutputOptions {
  std::string api;                 // "jack", "pulse", "alsa", "dummy"; empty = the first compiled API that works
  unsigned buffer_frames = 256;    // requested frames per callback (the device may grant another size)
  std::optional<unsigned> device;  // RtAudio device id; absent = the API's default output
  std::string device_name;         // or: the first output device whose name contains this text
  unsigned channels = 2;           // the mono synth on each channel
  std::size_t queue_capacity = 8192;
  std::string stream_name = "guitarist";  // JACK client name; its ports: out_left, out_right (1: out; more: out_N)
};

struct AudioDevice {
  unsigned id = 0;
  std::string name;
  unsigned output_channels = 0;
  bool is_default_output = false;
};

// Main thread. Output devices of an API ("" = default API). Throws InputError on an unknown API.
std::vector<AudioDevice> list_output_devices(const std::string& api);

class RealtimeOutput {
 public:
  // Opens the stream at config.sample_rate (not started yet).
  RealtimeOutput(const SynthConfig& config, const AudioOutputOptions& options);
  ~RealtimeOutput();
  RealtimeOutput(const RealtimeOutput&) = delete;
  RealtimeOutput& operator=(const RealtimeOutput&) = delete;

  void start();
  void stop();

  // Producer thread. False when the queue is full.
  bool push(const SoundEvent& event) noexcept;
  // Seconds of audio rendered so far: schedule events at time_s() + latency_s() or later.
  double time_s() const noexcept;
  double latency_s() const noexcept;
  // Over JACK: the server shut this client down (killed, or it dropped us). The stream is dead; its
  // clock stands still. Other APIs never say so: watch the clock (app/realtime_common.h).
  bool server_gone() const noexcept;
  std::uint64_t late_events() const noexcept;
  unsigned buffer_frames() const noexcept;  // granted by the device
  std::string api_name() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace gtr::synth
