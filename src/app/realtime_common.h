// What `play` and `live` share around the real-time audio stream: the --device choice and the end
// of a stream (damp the strings, let them fall silent, close). Main (app) thread only.
#pragma once

#ifdef GTR_WITH_AUDIO

#include <pthread.h>

#include <chrono>
#include <functional>
#include <memory>
#include <string>

#include "gtr/core/sound_event.h"
#include "gtr/synth/realtime_output.h"

namespace gtr::app {

// --device: an RtAudio device id (all digits) or a part of a device's name; empty keeps the
// API's default output.
void set_output_device(const std::string& device, synth::AudioOutputOptions& options);

// The output stream of `play` and `live`: `config` through the API, buffer and --device asked for
// (the JACK client "guitarist"), started when `start`. A failure is an InputError "no audio output (why)" and `advice`
// (what to try).
std::unique_ptr<synth::RealtimeOutput> open_output(const synth::SynthConfig& config, const std::string& api,
                                                   unsigned buffer_frames, const std::string& device, bool start,
                                                   const std::string& advice);

// Ends a performance on `out`: damps every string at `damp_at_s` (stream clock; pushed after
// everything already handed over), waits until the stream has played `tail_s` past that (never
// more than `max_wait_s` of wall time: a stalled stream would wait for ever) and stops the stream.
// `on_pushed` sees each damp the queue took (the recorder renders them too). A stream that fails
// to stop is reported as a warning on stderr, not thrown: the performance itself is over.
void finish_stream(synth::RealtimeOutput& out, double damp_at_s, double tail_s,
                   const std::function<void(const SoundEvent&)>& on_pushed = {}, double max_wait_s = 1.0);

// Whether the stream is gone, asked once per pass of a real-time loop: JACK said its server shut
// the client down (at once), or the stream clock stood still for 50 buffers and at least 1 s of
// wall time (a device that vanished, any API; the clock moves whenever the stream runs, paused or
// not). A lost stream is not finished: it can play no tail (finish_stream would wait on a dead clock).
class StreamWatch {
 public:
  explicit StreamWatch(const synth::RealtimeOutput& out);
  bool lost();
  // Why `out` was lost: "the audio stream stopped (jack: the JACK server is gone)" and the like.
  static std::string message(const synth::RealtimeOutput& out);

 private:
  const synth::RealtimeOutput& out_;
  double still_s_;
  double last_clock_s_;
  std::chrono::steady_clock::time_point last_progress_;
};

// The real-time priorities around a stream (`live`'s performer thread; Linux).
// Whether any other thread of this process runs real-time (SCHED_FIFO/SCHED_RR) above `priority`.
bool other_threads_realtime_above(int priority);
// Asks SCHED_FIFO 10 for `thread` when the audio threads are real-time themselves; how it runs, for
// the start line.
std::string make_performer_realtime(pthread_t thread);
// nice 10 for the calling thread (and the threads it starts): the picture never takes the CPU from
// what makes the sound.
void lower_this_threads_priority();

}  // namespace gtr::app

#endif
