#include "gtr/perform/live_performer.h"

#include <algorithm>
#include <limits>

namespace gtr::perform {

namespace {

// An expected chord (LivePerformer::Memory::expect) waits for its keys this much past their span
// the last time, and never longer than kExpectMax_s.
constexpr double kExpectSlack_s = 0.0005;
constexpr double kExpectMax_s = 0.015;
// A chord kept open until its press (revoice_until_pressed) is decided this long before it: its
// plucks reach the stream ahead of their time (the performer loop hands over what is due within a
// buffer and 3 ms).
constexpr double kPressLead_s = 0.003;

// The performer fingers each chord as one event as its notes come (the notes already sounded kept:
// LiveFingerer::pin_chord).
fingering::HandrixOptions revising(fingering::HandrixOptions o) {
  o.live_revise_chord = true;
  o.live_as_played = true;
  return o;
}

}  // namespace

LivePerformer::LivePerformer(const Fretboard& board, const fingering::HandrixOptions& fingering,
                             const LiveHandsOptions& hands, bool transpose, bool keep_report)
    : board_(&board),
      fingerer_(board, revising(fingering)),
      hands_(board, hands),
      ledger_(keep_report),
      transpose_(transpose) {
  sounding_pitch_.fill(-1);
  // The window stays inside the max delay and inside the fingering's chord (one event).
  gather_s_ = std::clamp(hands.gather_s, 0.0, std::min(hands.max_delay_s, fingering.chord_tolerance_s));
  same_instant_ = hands.same_instant_chords;
  revoice_ = hands.revoice_until_pressed;
  expect_ = hands.expect_chords;
  memory_.loose = hands.expect_after_one_event;
}

void LivePerformer::Memory::new_event(double t) {
  for (const std::uint64_t k : {event_key, event_key2}) {  // the event that ended: its shape, under its contexts
    if (k == 0 || event_keys == 0) continue;
    const std::size_t slot = k % kSlots;
    shape_key[slot] = k;
    shape_keys[slot] = static_cast<std::int8_t>(std::min(event_keys, 127));
    shape_first[slot] = static_cast<std::int8_t>(event_first);
    shape_span_s[slot] = static_cast<float>(event_last_s - event_first_s);
    shape_gap_s[slot] = static_cast<float>(event_second_s - event_first_s);
  }
  learn_key = prev != 0 || cur != 0 ? context(context(prev2, prev), cur) : 0;  // the new event's position goes here
  event_key = learn_key;
  event_keys = 0;
  event_first = -1;
  event_first_s = event_last_s = event_second_s = t;
  prev2 = prev;
  prev = cur;
  cur = 0;
}

void LivePerformer::Memory::add_pitch(int pitch, double t) {
  // Order-free: a chord's notes in any order are the same set.
  std::uint64_t h = static_cast<std::uint64_t>(pitch + 1) * 0xBF58476D1CE4E5B9ull;
  h ^= h >> 31;
  cur += h;
  if (event_keys++ == 0) {
    event_first = pitch & 127;
    event_key2 = loose ? context(prev + 0x632BE59BD9B4E019ull, static_cast<std::uint64_t>(event_first)) : 0;
  }
  if (event_keys == 2) event_second_s = t;
  event_last_s = t;
}

bool LivePerformer::Memory::expect(int& keys, double& span_s) const {
  for (const std::uint64_t k : {event_key, event_key2}) {
    if (k == 0) continue;
    const std::size_t slot = k % kSlots;
    if (shape_key[slot] != k) continue;  // unknown: the shorter context
    if (shape_keys[slot] < 2 || shape_first[slot] != event_first) return false;
    keys = shape_keys[slot];
    // Until its second key was due while only its first has come, then until its last.
    span_s = event_keys < 2 ? shape_gap_s[slot] : shape_span_s[slot];
    return true;
  }
  return false;
}

void LivePerformer::Memory::played_at(int hand_position) {
  if (learn_key == 0 || hand_position < 1) return;
  const std::size_t slot = learn_key % kSlots;
  key[slot] = learn_key;
  position[slot] = static_cast<std::int8_t>(std::min(hand_position, 127));
  learn_key = 0;
}

int LivePerformer::Memory::predict() const {
  if (prev == 0 || cur == 0) return 0;
  const std::uint64_t k = context(context(prev2, prev), cur);
  const std::size_t slot = k % kSlots;
  return key[slot] == k ? position[slot] : 0;
}

void LivePerformer::anticipate(double t, Step& out) {
  if (waiting_ > 0 || hands_.fretting()) return;
  const int next = memory_.predict();
  if (next <= 0 || next == hands_.hand_position()) return;
  // Only a move the hand could not make in time once the key comes: a nearer place is reached
  // from here anyway, and a wrong guess costs less where the hand is.
  hands_.reach(t, reach_);
  if (reach_.delay(next) > reach_.max_delay_s) hands_.move_to(next, t, out.events);
}

void LivePerformer::note_on(int key, int pitch, int velocity, double t, Step& out) {
  sounding_pitch_[static_cast<std::size_t>(key)] = pitch;
  if (!fingerer_.joins_chord(t)) {  // a new event: the last two name the context it follows
    memory_.new_event(t);
  }
  memory_.add_pitch(pitch, t);
  // A waiting chord this note cannot join is played first (at its window's end, which is not
  // later than now only if due: else now).
  if (waiting_ > 0 && !fingerer_.joins_chord(t)) {
    wait_until_s_ = std::min(wait_until_s_, t);
    play_waiting(out, true);
  }
  const bool joins = waiting_ > 0;
  double at = t;  // when the chord with this key is decided: what the hands can do then
  if (joins && gathered_) {
    at = wait_until_s_;
  } else if (same_instant_ && expect_) {
    // A chord this context led to before, its keys over a few ms then: its keys wait for the rest
    // (up to when they came then, and a little more), then are decided together. A key no chord
    // is known to follow waits for nothing.
    int keys = 0;
    double span = 0.0;
    if (memory_.expect(keys, span) && memory_.event_keys < keys)
      at = std::max(t, memory_.event_first_s + (span > 0.0 ? std::min(span + kExpectSlack_s, kExpectMax_s) : 0.0));
  }
  hands_.reach(at, reach_);
  reach_.max_delay_s -= at - (joins ? waiting_notes_[0].t_s : t);  // against the first waiting key's deadline
  const fingering::NoteFingering f = fingerer_.on_note(pitch, t, velocity, &reach_);
  // Waits when it joins a waiting chord, or when its hand must move (it could not sound now
  // anyway), or (same_instant_chords) until the clock passes its instant: keys that came at once
  // are one chord, decided together; the performer loop calls on_time(now) once it popped them all.
  const bool moves = gather_s_ > 0.0 && f.fret > 0 && reach_.hand_position > 0 && reach_.delay(f.hand_position) > 0.0;
  // A key no string plays is no note of the chord (the fingering kept none): its miss at once.
  if (f.fret < 0 && f.unplayable == fingering::Unplayable::kNone) {
    LiveNote& note = next_note(out);
    hands_.on_note(pitch, velocity, f, t, note, out.events);
    ledger_.add(note);
    return;
  }
  if (joins || moves || same_instant_) {
    if (!joins) {
      wait_until_s_ = moves ? t + gather_s_ : at;
      gathered_ = moves;
      pressing_ = false;
      if (moves) hands_.move_to(f.hand_position, t, out.events);  // the hand sets off at once
    } else if (!gathered_) {
      // Joins a chord whose hand is on its way (or that waits for its expected keys): decided
      // again at its instant, or when the rest of it was due.
      wait_until_s_ = at;
      pressing_ = false;
    }
    waiting_notes_[static_cast<std::size_t>(waiting_++)] = {key, pitch, velocity, t};
    return;
  }
  LiveNote& note = next_note(out);
  play(fingerer_.chord_size() - 1, pitch, velocity, f, t, note, out, -1.0);
  ledger_.add(note);
  fingerer_.pin_chord();
  if (f.fret > 0) {
    memory_.played_at(f.hand_position);
  }
  anticipate(t, out);  // open strings only: the hand is free at once
}

void LivePerformer::play(int k, int pitch, int velocity, const fingering::NoteFingering& f, double t, LiveNote& note,
                         Step& out, double start_s) {
  const int lead = fingerer_.chord_lead(k);
  if (lead >= 0 && lead != k) {
    // A unison copy: the string its first note sounds is the sound of both keys (no second stroke).
    note = chord_notes_[static_cast<std::size_t>(lead)];
    note.asked_s = t;
    note.pitch = pitch;
    note.velocity = velocity;
    note.fingering = f;
    note.unison_copy = true;
  } else {
    hands_.on_note(pitch, velocity, f, t, note, out.events, start_s);
  }
  if (k >= 0 && k < fingering::LiveFingerer::kMaxChordKeys) chord_notes_[static_cast<std::size_t>(k)] = note;
}

bool LivePerformer::start_pressing(Step& out) {
  const int m = fingerer_.chord_size();
  int c = 0;  // the chord's stopped notes' hand position, as last re-solved
  for (int k = m - waiting_; k < m; ++k) {
    const fingering::NoteFingering f = fingerer_.chord_note(k);
    if (f.fret > 0) c = f.hand_position;
  }
  if (c <= 0) return false;
  const double t = wait_until_s_;
  hands_.reach(t, reach_);
  const double d = reach_.delay(c);
  if (d <= kPressLead_s) return false;  // under the fingers (or nearly): decided now
  hands_.move_to(c, t, out.events);
  wait_until_s_ = std::min(t + d, waiting_notes_[0].t_s + reach_.max_delay_s) - kPressLead_s;
  pressing_ = set_off_ = true;
  press_until_s_ = wait_until_s_;
  return true;
}

void LivePerformer::play_waiting(Step& out, bool now) {
  const int m = fingerer_.chord_size();
  const double t = wait_until_s_;
  // (A chord gathered over a window keeps one shape: LiveHandsOptions::gather_s.)
  if (same_instant_ && !gathered_ && waiting_ > 1 && m == waiting_ && !fingerer_.chord_fits()) {
    if (!now && set_off_ && !pressing_ && t < press_until_s_) {
      // A chord whose hand set off, no longer held in time with its newest key: its other keys
      // may still come (the whole decides with them); played note by note at its press.
      wait_until_s_ = press_until_s_;
      pressing_ = true;
      return;
    }
    // The whole chord is beyond the hand (not held, or not in time): played note by note as the
    // keys came, each placed around those sounded (its first notes where the hand reaches).
    fingerer_.restart_chord();
    for (int k = 0; k < waiting_; ++k) {
      const Waiting& w = waiting_notes_[static_cast<std::size_t>(k)];
      hands_.reach(t, reach_);
      reach_.max_delay_s -= t - w.t_s;
      const fingering::NoteFingering f = fingerer_.on_note(w.pitch, w.t_s, w.velocity, &reach_);
      LiveNote& note = next_note(out);
      play(fingerer_.chord_size() - 1, w.pitch, w.velocity, f, w.t_s, note, out, t);
      ledger_.add(note);
      fingerer_.pin_chord();
      if (f.fret > 0) {
        memory_.played_at(f.hand_position);
      }
    }
    waiting_ = 0;
    gathered_ = pressing_ = set_off_ = false;
    anticipate(t, out);
    return;
  }
  // A chord whose hand must move stays open until its fingers can press (it could not sound
  // sooner): keys that come meanwhile are voiced with it (revoice_until_pressed).
  if (!now && revoice_ && same_instant_ && !gathered_ && !pressing_ && start_pressing(out)) return;
  // The chord's notes as the fingering re-solved it with its newest note (chord_note k: the k-th
  // note of the event; the waiting ones are its last waiting_).
  for (int k = 0; k < waiting_; ++k) {
    const Waiting& w = waiting_notes_[static_cast<std::size_t>(k)];
    const fingering::NoteFingering f = fingerer_.chord_note(m - waiting_ + k);
    LiveNote& note = next_note(out);
    play(m - waiting_ + k, w.pitch, w.velocity, f, w.t_s, note, out, t);
    ledger_.add(note);
    if (f.fret > 0) {
      memory_.played_at(f.hand_position);
    }
  }
  waiting_ = 0;
  gathered_ = pressing_ = set_off_ = false;
  fingerer_.pin_chord();
  anticipate(t, out);
}

void LivePerformer::on_message(std::uint8_t status, std::uint8_t data1, std::uint8_t data2, double t, Step& out) {
  out.events.count = 0;
  out.note_count = 0;
  play_due(t, out);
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
    note_on(key, pitch, data2, t, out);
    return;
  }
  // Anything else ends a waiting chord now: a key released or the pedal acts on what sounds.
  const bool relevant = type == 0x80 || type == 0x90 || (type == 0xB0 && (data1 == 64 || data1 == 120 || data1 == 123));
  if (relevant && waiting_ > 0) {
    wait_until_s_ = std::min(wait_until_s_, t);
    play_waiting(out, true);
  }
  if (type == 0x80 || type == 0x90) {
    const int pitch = sounding_pitch_[static_cast<std::size_t>(key)];
    if (pitch >= 0) {
      fingerer_.on_note_off(pitch, t);
      hands_.on_note_off(pitch, t, out.events);
      ledger_.note_off(pitch, t);
      sounding_pitch_[static_cast<std::size_t>(key)] = -1;
      anticipate(t, out);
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

void LivePerformer::on_time(double t_s, Step& out) {
  out.events.count = 0;
  out.note_count = 0;
  // The clock has reached the waiting chord's instant, its window's end or its press.
  while (waiting_ > 0 && wait_until_s_ <= t_s) play_waiting(out, false);
}

double LivePerformer::next_deadline_s() const {
  return waiting_ > 0 ? wait_until_s_ : std::numeric_limits<double>::infinity();
}

}  // namespace gtr::perform
