#include "gtr/perform/transport.h"

#include <algorithm>

#include "gtr/core/guitar.h"

namespace gtr::perform {

Transport::Transport(const std::vector<SoundEvent>& events, double end_s) : events_(&events), end_s_(end_s) {}

void Transport::start(double stream_s, double piece_s) {
  paused_ = false;
  reanchor(stream_s, piece_s);
  next_ = static_cast<std::size_t>(std::lower_bound(events_->begin(), events_->end(), piece_s,
                                                    [](const SoundEvent& e, double t) { return e.time_s < t; }) -
                                   events_->begin());
}

void Transport::reanchor(double stream_s, double piece_s) {
  stream_anchor_ = std::max(stream_s, last_out_stream_s_);
  piece_anchor_ = piece_s;
}

double Transport::piece_time(double stream_s) const {
  if (paused_) return paused_piece_s_;
  return std::max(piece_anchor_, piece_anchor_ + (stream_s - stream_anchor_) * tempo_);
}

void Transport::take_due(double until_stream_s, std::vector<SoundEvent>& out) {
  if (paused_) return;
  while (next_ < events_->size()) {
    SoundEvent e = (*events_)[next_];
    const double t = to_stream(e.time_s);
    if (t >= until_stream_s) break;
    e.time_s = std::max(t, last_out_stream_s_);
    last_out_stream_s_ = e.time_s;
    out.push_back(e);
    ++next_;
  }
}

void Transport::damp_all(double stream_s, std::vector<SoundEvent>& out) {
  const double t = std::max(stream_s, last_out_stream_s_);
  for (int s = 1; s <= kStrings; ++s) out.push_back({t, s, 0, 0.0f, SoundKind::kDamp});
  last_out_stream_s_ = t;
}

void Transport::pause(double stream_s, std::vector<SoundEvent>& out) {
  if (paused_) return;
  paused_piece_s_ = piece_time(stream_s);
  paused_ = true;
  damp_all(stream_s, out);
}

void Transport::resume(double stream_s) {
  if (!paused_) return;
  paused_ = false;
  reanchor(stream_s, paused_piece_s_);
}

void Transport::toggle_pause(double stream_s, std::vector<SoundEvent>& out) {
  if (paused_)
    resume(stream_s);
  else
    pause(stream_s, out);
}

void Transport::seek(double stream_s, double piece_s, std::vector<SoundEvent>& out) {
  // The piece starts at 0 or at its first event, whichever is earlier (a chord's strokes at 0 s
  // cross their strings a hair before).
  const double start_s = events_->empty() ? 0.0 : std::min(0.0, events_->front().time_s);
  piece_s = std::clamp(piece_s, start_s, std::max(start_s, end_s_));
  damp_all(stream_s, out);
  const bool was_paused = paused_;
  start(stream_s, piece_s);
  if (was_paused) {
    paused_ = true;
    paused_piece_s_ = piece_s;
  }
}

void Transport::set_tempo(double stream_s, double factor) {
  factor = std::clamp(factor, 0.05, 20.0);
  const double now = piece_time(stream_s);
  tempo_ = factor;
  if (!paused_) reanchor(stream_s, now);
}

}  // namespace gtr::perform
