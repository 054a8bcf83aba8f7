#include "gtr/perform/live_performer.h"

#include <limits>

namespace gtr::perform {

LivePerformer::LivePerformer(const Fretboard& board, const fingering::HandrixOptions& fingering, const LiveHandsOptions& hands,
                             bool transpose, bool keep_report)
    : board_(&board), fingerer_(board, fingering), hands_(board, hands), ledger_(keep_report), transpose_(transpose) {
  sounding_pitch_.fill(-1);
}

void LivePerformer::on_message(std::uint8_t status, std::uint8_t data1, std::uint8_t data2, double t, Step& out) {
  out.events.count = 0;
  out.note_count = 0;
  const int type = status & 0xF0;
  const int key = data1 & 0x7F;
  if (type == 0x90 && data2 > 0) {
    int pitch = key;
    if (transpose_ && pitch < 128) {
      const int p0 = pitch;
      while (pitch < board_->lowest_pitch()) pitch += 12;
      while (pitch > board_->highest_pitch()) pitch -= 12;
      transposed_ += pitch != p0;
    }
    const fingering::NoteFingering f = fingerer_.on_note(pitch, t, data2);
    sounding_pitch_[static_cast<std::size_t>(key)] = pitch;
    LiveNote& note = out.notes[static_cast<std::size_t>(out.note_count++)];
    hands_.on_note(pitch, data2, f, t, note, out.events);
    ledger_.add(note);
  } else if (type == 0x80 || type == 0x90) {
    const int pitch = sounding_pitch_[static_cast<std::size_t>(key)];
    if (pitch >= 0) {
      fingerer_.on_note_off(pitch, t);
      hands_.on_note_off(pitch, t, out.events);
      ledger_.note_off(pitch, t);
      sounding_pitch_[static_cast<std::size_t>(key)] = -1;
    }
  } else if (type == 0xB0 && data1 == 64) {
    hands_.on_sustain(data2 >= 64, t, out.events);
  } else if (type == 0xB0 && (data1 == 123 || data1 == 120)) {
    hands_.all_notes_off(t, out.events);
    for (std::size_t k = 0; k < sounding_pitch_.size(); ++k)
      if (sounding_pitch_[k] >= 0) {
        fingerer_.on_note_off(sounding_pitch_[k], t);
        ledger_.note_off(sounding_pitch_[k], t);
        sounding_pitch_[k] = -1;
      }
  }
}

void LivePerformer::on_time(double /*t_s*/, Step& out) {
  out.events.count = 0;
  out.note_count = 0;
}

double LivePerformer::next_deadline_s() const { return std::numeric_limits<double>::infinity(); }

}  // namespace gtr::perform
