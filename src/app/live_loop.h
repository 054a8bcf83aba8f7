// The performer loop of `guitarist live` (see cmd_live.cpp for the threads): MIDI messages popped
// from the input's queue into perform::LivePerformer, its sound events kept in time order and
// handed to the stream shortly before they are due, the recording and the window fed the same.
// Runs on the performer thread; the audio callback only renders.
#pragma once

#if defined(GTR_WITH_AUDIO) && defined(GTR_WITH_LIVE_MIDI)

#include <atomic>
#include <cstdint>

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

}  // namespace gtr::app

#endif
