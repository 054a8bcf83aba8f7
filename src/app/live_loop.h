// The performer loop of `guitarist live` (see cmd_live.cpp for the threads), and its thread beside
// the window when there is one: MIDI messages popped from the input's queue into
// perform::LivePerformer, its sound events kept in time order and handed to the stream shortly
// before they are due, the recording and the window fed the same. The loop runs on the performer
// thread; the audio callback only renders.
#pragma once

#if defined(GTR_WITH_AUDIO) && defined(GTR_WITH_LIVE_MIDI)

#include <atomic>
#include <cstdint>
#include <functional>
#include <string>

#include "gtr/midi/live_input.h"
#include "gtr/perform/live_performer.h"
#include "gtr/synth/realtime_output.h"
#include "gtr/synth/wav_recorder.h"
#include "live_view.h"

namespace gtr::app {

// What the performer loop works with: set up on the main thread before it starts, read back after.
struct LiveSession {
  bool quiet = false;  // no status line
  perform::LivePerformer& performer;
  synth::RealtimeOutput& out;
  midi::LiveMidiInput& in;
  synth::WavRecorder* recorder;  // null without --record
  double rate = 48000.0;
  double buffer_s = 0.0;
  // Results:
  double last_pushed_s = 0.0;
  std::uint64_t pushed = 0, dropped_events = 0, view_dropped = 0;
  bool audio_lost = false;
};

// The performer: MIDI in, the fingering and the hands, events out, until `quit` or a signal. With a
// `view`, every note and every event handed to the stream is also sent to the window (never waited
// for: a full queue only costs the picture a note).
void perform_loop(LiveSession& s, const std::atomic<bool>& quit, LiveViewQueue* view);

#if defined(GTR_WITH_RENDER)
// perform_loop on a thread of its own and the window on this one (GLFW wants the main thread). The
// performer is started first and waits at a gate: this thread then starts the stream, lowers its
// own priority (nice 10) and only then creates the GL context, so the picture, and the rasterizer
// threads a software GL driver (llvmpipe) starts from this thread, never take the CPU from what
// makes the sound (the JACK server, its clients, the performer), which keep theirs. `say_started`
// gets the performer thread's priority once it runs. Returns when the performance ends (a signal,
// the window closed, `quit`); rethrows what the performer threw.
void perform_with_window(LiveSession& s, std::atomic<bool>& quit, const Fretboard& board, const std::string& skill,
                         const std::string& camera, const std::function<void(const std::string&)>& say_started);
#endif

}  // namespace gtr::app

#endif
