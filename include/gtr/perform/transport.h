// The transport of a real-time performance: maps piece time to the audio stream's clock through
// pause, seek and tempo changes, and hands out the performance's events when they fall due, in
// stream-clock time order (what a real-time SoundEvent queue requires). Plain logic, no threads or
// devices: the app's play loop calls it from one thread.
#pragma once

#include <cstddef>
#include <vector>

#include "gtr/core/sound_event.h"

namespace gtr::perform {

class Transport {
 public:
  // `events` sorted by piece time; they must outlive the transport.
  explicit Transport(const std::vector<SoundEvent>& events, double end_s);

  // Piece time `piece_s` sounds at stream time `stream_s`.
  void start(double stream_s, double piece_s = 0.0);
  double piece_time(double stream_s) const;

  // Appends the events whose stream time is before `until_stream_s`, retimed to the stream clock.
  void take_due(double until_stream_s, std::vector<SoundEvent>& out);
  // Pause damps every string (at `stream_s`, or after the last event handed out if later).
  void pause(double stream_s, std::vector<SoundEvent>& out);
  void resume(double stream_s);
  void toggle_pause(double stream_s, std::vector<SoundEvent>& out);
  // Jumps to `piece_s` (clamped to the piece, which starts at 0 or at its first event if that is
  // earlier), damping what rings.
  void seek(double stream_s, double piece_s, std::vector<SoundEvent>& out);
  // Tempo factor (1 = as written, 2 = twice as fast), from `stream_s` on.
  void set_tempo(double stream_s, double factor);

  bool paused() const { return paused_; }
  double tempo() const { return tempo_; }
  double end_s() const { return end_s_; }
  bool finished(double stream_s) const { return !paused_ && piece_time(stream_s) >= end_s_; }

 private:
  double to_stream(double piece_s) const { return stream_anchor_ + (piece_s - piece_anchor_) / tempo_; }
  void damp_all(double stream_s, std::vector<SoundEvent>& out);
  void reanchor(double stream_s, double piece_s);

  const std::vector<SoundEvent>* events_;
  double end_s_;
  std::size_t next_ = 0;
  double stream_anchor_ = 0.0, piece_anchor_ = 0.0;
  double tempo_ = 1.0;
  bool paused_ = false;
  double paused_piece_s_ = 0.0;
  double last_out_stream_s_ = 0.0;  // events leave in non-decreasing stream time
};

}  // namespace gtr::perform
