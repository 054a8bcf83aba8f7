#include "gtr/perform/live_hands.h"

#include <algorithm>
#include <cmath>

namespace gtr::perform {

namespace {

// A damp may not come before the pluck it ends: the string sounds at least this long.
constexpr double kMinRing_s = 0.001;

}  // namespace

LiveHands::LiveHands(const Fretboard& board, const LiveHandsOptions& options) : board_(&board), options_(options) {}

double LiveHands::hand_y_mm(double t_s) const {
  if (target_position_ < 0) return -1.0;
  if (t_s >= t1_s_ || t1_s_ <= t0_s_) return y1_mm_;
  if (t_s <= t0_s_) return y0_mm_;
  return y0_mm_ + (y1_mm_ - y0_mm_) * min_jerk((t_s - t0_s_) / (t1_s_ - t0_s_));
}

double LiveHands::finger_offset_mm(double t_s) const {
  const double off = hand_y_mm(t_s) - y1_mm_;
  const double reach = std::max(0.0, options_.limits.finger_reach_mm);
  if (std::abs(off) <= reach) return 0.0;
  return off > 0.0 ? off - reach : off + reach;
}

double LiveHands::reach_time_s(double t_s) const {
  if (finger_offset_mm(t_s) == 0.0 || t_s >= t1_s_) return t_s;
  // The remaining offset shrinks monotonically along the minimum-jerk path: bisect for the moment
  // it falls to the reach (40 halvings: far below a sample).
  double lo = std::max(t_s, t0_s_), hi = t1_s_;
  for (int i = 0; i < 40; ++i) {
    const double mid = 0.5 * (lo + hi);
    (finger_offset_mm(mid) == 0.0 ? hi : lo) = mid;
  }
  return hi;
}

void LiveHands::reach(double t_s, fingering::LiveReach& out) const {
  out.max_delay_s = options_.max_delay_s;
  out.hand_position = std::max(0, target_position_);
  const int capo = board_->spec().capo;
  const double y_now = hand_y_mm(t_s);
  const double reach = std::max(0.0, options_.limits.finger_reach_mm);
  for (int c = 0; c < fingering::LiveReach::kPositions; ++c) {
    double& d = out.press_delay_s[static_cast<std::size_t>(c)];
    if (target_position_ < 0 || c == 0) {
      d = 0.0;  // unplaced: the hand is already where the first note needs it
    } else if (c == target_position_) {
      d = reach_time_s(t_s) - t_s;
    } else {
      // A new shift from here (as on_note starts it): the finger presses once the hand is within
      // its reach of the target, at min_jerk(u) = 1 - reach / D of the move.
      const double dist = std::abs(board_->fret_y_mm(std::min(c, board_->max_fret()) + capo) - y_now);
      d = dist <= reach ? 0.0 : min_jerk_inverse(1.0 - reach / dist) * options_.limits.shift_duration_s(dist);
    }
  }
}

int LiveHands::fret_space_at(double y_mm) const {
  const int capo = board_->spec().capo;
  for (int f = 1; f <= board_->max_fret(); ++f)
    if (board_->fret_y_mm(f + capo) >= y_mm) return f;
  return board_->max_fret();
}

void LiveHands::damp(int string, double t_s, LiveEvents& out) {
  StringState& st = strings_[static_cast<std::size_t>(string - 1)];
  if (st.pitch < 0) return;
  const double at = std::max(t_s, st.plucked_s + kMinRing_s);
  out.add({at, string, 0, 0.0f, SoundKind::kDamp});
  st = StringState{};
  st.plucked_s = at;  // once silent: the time of its last event (the damp), see on_note
}

void LiveHands::on_note(int pitch, int velocity, const fingering::NoteFingering& f, double t_s, LiveNote& note,
                        LiveEvents& out, double start_s) {
  note = LiveNote{};
  note.asked_s = t_s;
  note.pitch = pitch;
  note.velocity = velocity;
  note.fingering = f;
  if (f.fret < 0 || f.string < 1 || f.string > kStrings) {  // no string of this guitar plays it
    note.status = NoteStatus::kMissed;
    // Left out of its chord by the fingering (no hand holds it with the rest), or no string at all.
    note.cause = f.unplayable == fingering::Unplayable::kSpan      ? MissCause::kSpan
                 : f.unplayable == fingering::Unplayable::kFingers ? MissCause::kNoFinger
                 : f.unplayable == fingering::Unplayable::kStrings ? MissCause::kSharedString
                                                                   : MissCause::kOutOfReach;
    note.arrival_s = note.sounded_s = t_s;
    note.sounded_fret = -1;
    note.sounded_pitch = -1;
    return;
  }
  const double start = std::max(t_s, start_s);
  double sounded_s = start;
  int fret = f.fret;
  if (f.fret > 0) {
    const int hp = std::max(1, f.hand_position);
    if (target_position_ < 0) {  // unplaced: the hand is already where the first note needs it
      y0_mm_ = y1_mm_ = board_->fret_y_mm(hp + board_->spec().capo);
      t0_s_ = t1_s_ = start;
      target_position_ = hp;
    } else {
      move_to(hp, start, out);
    }
    note.needs_shift = t1_s_ > t_s;
    note.arrival_s = reach_time_s(start);
    const double deadline = t_s + options_.max_delay_s;
    if (note.arrival_s <= deadline + 1e-12) {
      sounded_s = note.arrival_s;
    } else {
      // Too late: pluck at the deadline whatever the finger is over. The finger is stretched as far
      // as it reaches toward its target, so it is offset from it by the hand's remaining offset
      // less that reach.
      sounded_s = deadline;
      const double target_y = board_->press_point(f.string, f.fret).y;
      const double finger_y = target_y + finger_offset_mm(deadline);
      fret = fret_space_at(finger_y);
      note.fingertip_error_mm = std::abs(finger_y - target_y);
    }
  } else {
    note.arrival_s = start;
  }
  // Never before the string's last event: a damp of its previous note can be later than this
  // note-on (a damp waits kMinRing_s after its pluck, or a delayed pluck, when keys come in a
  // burst), and it would silence this pluck.
  sounded_s = std::max(sounded_s, strings_[static_cast<std::size_t>(f.string - 1)].plucked_s);
  note.sounded_s = sounded_s;
  note.sounded_fret = fret;
  note.sounded_pitch = board_->pitch(f.string, fret);
  if (note.sounded_pitch != pitch) {
    note.status = NoteStatus::kWrong;
    note.cause = MissCause::kTooFast;
  } else if (sounded_s - t_s > options_.onset_tolerance_s + 1e-12) {
    note.status = NoteStatus::kLate;
    note.cause = MissCause::kTooFast;
  } else {
    note.status = NoteStatus::kHit;
    if (fret == f.fret) note.fingertip_error_mm = 0.0;
  }
  const float v = static_cast<float>(std::clamp(velocity, 1, 127)) / 127.0f;
  out.add({sounded_s, f.string, note.sounded_pitch, v, SoundKind::kPluck});
  strings_[static_cast<std::size_t>(f.string - 1)] = StringState{pitch, fret, sounded_s, false};
}

void LiveHands::move_to(int position, double t_s, LiveEvents& out) {
  if (target_position_ < 0 || position < 1 || position == target_position_) return;
  // A new shift, from wherever the hand is now on its path. The fingers lift: strings fretted at
  // the old position stop.
  const double y_now = hand_y_mm(t_s);
  const double y_target = board_->fret_y_mm(position + board_->spec().capo);
  for (int s = 1; s <= kStrings; ++s)
    if (strings_[static_cast<std::size_t>(s - 1)].fret > 0) damp(s, t_s, out);
  y0_mm_ = y_now;
  y1_mm_ = y_target;
  t0_s_ = t_s;
  t1_s_ = t_s + options_.limits.shift_duration_s(y_target - y_now);
  target_position_ = position;
}

bool LiveHands::fretting() const {
  for (const StringState& st : strings_)
    if (st.pitch >= 0 && st.fret > 0) return true;
  return false;
}

void LiveHands::on_note_off(int pitch, double t_s, LiveEvents& out) {
  // The string sounding this key (the most recently plucked, if two share the pitch).
  int best = 0;
  for (int s = 1; s <= kStrings; ++s) {
    const StringState& st = strings_[static_cast<std::size_t>(s - 1)];
    if (st.pitch == pitch && !st.held_by_pedal &&
        (best == 0 || st.plucked_s > strings_[static_cast<std::size_t>(best - 1)].plucked_s))
      best = s;
  }
  if (best == 0) return;
  if (sustain_)
    strings_[static_cast<std::size_t>(best - 1)].held_by_pedal = true;
  else
    damp(best, t_s, out);
}

void LiveHands::on_sustain(bool down, double t_s, LiveEvents& out) {
  if (down == sustain_) return;
  sustain_ = down;
  if (down) return;
  for (int s = 1; s <= kStrings; ++s)
    if (strings_[static_cast<std::size_t>(s - 1)].held_by_pedal) damp(s, t_s, out);
}

void LiveHands::all_notes_off(double t_s, LiveEvents& out) {
  for (int s = 1; s <= kStrings; ++s) damp(s, t_s, out);
}

}  // namespace gtr::perform
