// The live hands model: when a live note sounds and what, from the hand's shift limits.
#include <gtest/gtest.h>

#include <cmath>

#include "gtr/fingering/handrix.h"
#include "gtr/perform/live_hands.h"

using namespace gtr;
using perform::LiveEvents;
using perform::LiveHands;
using perform::LiveNote;
using perform::NoteStatus;

namespace {

fingering::NoteFingering fretted(int string, int fret, int finger, int hand_position) {
  fingering::NoteFingering f;
  f.string = string;
  f.fret = fret;
  f.finger = finger;
  f.hand_position = hand_position;
  return f;
}

const SoundEvent* find_kind(const LiveEvents& ev, SoundKind kind, int string = 0) {
  for (int i = 0; i < ev.count; ++i) {
    const SoundEvent& e = ev.items[static_cast<std::size_t>(i)];
    if (e.kind == kind && (string == 0 || e.string == string)) return &e;
  }
  return nullptr;
}

}  // namespace

TEST(LiveHands, OpenStringAndFretUnderAFingerSoundAtOnce) {
  Fretboard board;
  LiveHands hands(board);
  LiveNote n;
  LiveEvents ev;
  fingering::NoteFingering open;
  open.string = 1;
  open.fret = 0;
  hands.on_note(64, 100, open, 1.0, n, ev);
  EXPECT_EQ(n.status, NoteStatus::kHit);
  EXPECT_DOUBLE_EQ(n.sounded_s, 1.0);
  ASSERT_NE(find_kind(ev, SoundKind::kPluck), nullptr);
  EXPECT_EQ(find_kind(ev, SoundKind::kPluck)->pitch, 64);

  ev.count = 0;
  hands.on_note(60, 100, fretted(2, 1, 1, 1), 1.2, n, ev);  // the hand is placed by its first fretted note
  EXPECT_EQ(n.status, NoteStatus::kHit);
  EXPECT_FALSE(n.needs_shift);
  EXPECT_DOUBLE_EQ(n.sounded_s, 1.2);
  ev.count = 0;
  hands.on_note(62, 100, fretted(2, 3, 3, 1), 1.4, n, ev);  // same position, another finger
  EXPECT_EQ(n.status, NoteStatus::kHit);
  EXPECT_DOUBLE_EQ(n.sounded_s, 1.4);
  EXPECT_EQ(find_kind(ev, SoundKind::kPluck)->pitch, 62);
  EXPECT_NEAR(find_kind(ev, SoundKind::kPluck)->velocity, 100.0f / 127.0f, 1e-6);
}

TEST(LiveHands, AShiftThatArrivesInTimeSoundsRightWhenTheFingerReachesItsFret) {
  Fretboard board;
  perform::LiveHandsOptions o;
  o.max_delay_s = 0.200;
  LiveHands hands(board, o);
  LiveNote n;
  LiveEvents ev;
  hands.on_note(65, 90, fretted(1, 1, 1, 1), 0.0, n, ev);
  ev.count = 0;
  // Position 1 -> 3: the hand moves from fret wire 1 to fret wire 3 (about 70 mm).
  hands.on_note(69, 90, fretted(1, 5, 3, 3), 1.0, n, ev);
  const double T = o.limits.shift_duration_s(board.fret_y_mm(3) - board.fret_y_mm(1));
  ASSERT_LE(T, o.max_delay_s);
  EXPECT_TRUE(n.needs_shift);
  // The finger presses part-way: when the hand is still finger_reach_mm short of its target.
  EXPECT_GT(n.arrival_s, 1.0);
  EXPECT_LT(n.arrival_s, 1.0 + T - 0.005);
  EXPECT_NEAR(board.fret_y_mm(3) - hands.hand_y_mm(n.arrival_s), o.limits.finger_reach_mm, 1e-6);
  EXPECT_GT(board.fret_y_mm(3) - hands.hand_y_mm(n.arrival_s - 0.001), o.limits.finger_reach_mm);
  EXPECT_NEAR(n.sounded_s, n.arrival_s, 1e-12);
  EXPECT_EQ(n.sounded_pitch, 69);
  EXPECT_EQ(n.status, n.sounded_s - 1.0 > 0.050 ? NoteStatus::kLate : NoteStatus::kHit);
  const SoundEvent* pluck = find_kind(ev, SoundKind::kPluck);
  ASSERT_NE(pluck, nullptr);
  EXPECT_EQ(pluck->pitch, 69);
  EXPECT_NEAR(pluck->time_s, n.sounded_s, 1e-12);
  // The fretted string 1 was lifted at the shift's start.
  const SoundEvent* lift = find_kind(ev, SoundKind::kDamp, 1);
  ASSERT_NE(lift, nullptr);
  EXPECT_NEAR(lift->time_s, 1.0, 1e-9);

  // Without the reach the finger waits for the whole shift.
  perform::LiveHandsOptions rigid = o;
  rigid.limits.finger_reach_mm = 0.0;
  LiveHands stiff(board, rigid);
  stiff.on_note(65, 90, fretted(1, 1, 1, 1), 0.0, n, ev);
  stiff.on_note(69, 90, fretted(1, 5, 3, 3), 1.0, n, ev);
  EXPECT_NEAR(n.arrival_s, 1.0 + T, 1e-9);
}

// The default limits, one fret up and down from every position: the finger reaches its fret
// before the max delay (a guitarist shifts one fret in well under 50 ms), so it sounds right.
TEST(LiveHands, AOneFretShiftSoundsRightWithinTheDefaultMaxDelay) {
  Fretboard board;
  for (int p = 1; p <= 11; ++p)
    for (int dir : {+1, -1}) {
      const int from = dir > 0 ? p : p + 1, to = from + dir;
      LiveHands hands(board);
      LiveNote n;
      LiveEvents ev;
      hands.on_note(board.pitch(2, from), 90, fretted(2, from, 1, from), 0.0, n, ev);
      hands.on_note(board.pitch(2, to + 1), 90, fretted(2, to + 1, 2, to), 1.0, n, ev);
      EXPECT_TRUE(n.needs_shift);
      EXPECT_LE(n.sounded_s - 1.0, 0.050) << from << " -> " << to;
      EXPECT_EQ(n.status, NoteStatus::kHit) << from << " -> " << to;
      EXPECT_EQ(n.sounded_pitch, board.pitch(2, to + 1));
    }
}

// A two-fret shift near the nut (~70 mm) needs faster hand limits than the defaults to arrive
// within 50 ms; with a peak speed of 2 m/s and 8 g it does from every position, while a jump of six
// frets still cannot and sounds a wrong note.
TEST(LiveHands, WithFasterLimitsATwoFretShiftArrivesAndAJumpDoesNot) {
  Fretboard board;
  perform::LiveHandsOptions o;
  o.limits.hand_speed_mm_s = 2000.0;
  o.limits.hand_accel_mm_s2 = 80000.0;
  for (int p = 1; p <= 10; ++p) {
    LiveHands hands(board, o);
    LiveNote n;
    LiveEvents ev;
    hands.on_note(board.pitch(3, p), 90, fretted(3, p, 1, p), 0.0, n, ev);
    hands.on_note(board.pitch(3, p + 2), 90, fretted(3, p + 2, 1, p + 2), 1.0, n, ev);
    EXPECT_LE(n.sounded_s - 1.0, 0.050) << p;
    EXPECT_EQ(n.status, NoteStatus::kHit) << p;
    hands.on_note(board.pitch(3, p + 8), 90, fretted(3, p + 8, 1, p + 8), 2.0, n, ev);
    EXPECT_GT(n.arrival_s - 2.0, 0.050) << p;
    EXPECT_EQ(n.status, NoteStatus::kWrong) << p;
  }
  // With the default limits the same two-fret shift at the nut does not arrive in time.
  LiveHands slow(board);
  LiveNote n;
  LiveEvents ev;
  slow.on_note(board.pitch(3, 1), 90, fretted(3, 1, 1, 1), 0.0, n, ev);
  slow.on_note(board.pitch(3, 3), 90, fretted(3, 3, 1, 3), 1.0, n, ev);
  EXPECT_GT(n.arrival_s - 1.0, 0.050);
}

TEST(LiveHands, AFastHandShiftsWithinTheDefaultMaxDelayAndHits) {
  Fretboard board;
  perform::LiveHandsOptions o;  // max delay 50 ms
  o.limits.min_shift_s = 0.020;
  o.limits.hand_speed_mm_s = 6000.0;
  o.limits.hand_accel_mm_s2 = 400000.0;
  LiveHands hands(board, o);
  LiveNote n;
  LiveEvents ev;
  hands.on_note(65, 90, fretted(1, 1, 1, 1), 0.0, n, ev);
  hands.on_note(69, 90, fretted(1, 5, 2, 4), 0.5, n, ev);
  EXPECT_TRUE(n.needs_shift);
  EXPECT_GT(n.sounded_s, 0.5);
  EXPECT_LE(n.sounded_s, 0.5 + o.max_delay_s);
  EXPECT_EQ(n.status, NoteStatus::kHit);
  EXPECT_EQ(n.sounded_pitch, 69);
}

TEST(LiveHands, PastTheMaxDelayTheFingerSoundsWhereItIsAWrongNote) {
  Fretboard board;
  LiveHands hands(board);  // default limits: a shift of 11 frets takes far more than 50 ms
  LiveNote n;
  LiveEvents ev;
  hands.on_note(65, 90, fretted(1, 1, 1, 1), 0.0, n, ev);
  ev.count = 0;
  hands.on_note(76, 90, fretted(1, 12, 1, 12), 2.0, n, ev);
  EXPECT_TRUE(n.needs_shift);
  EXPECT_GT(n.arrival_s, 2.0 + 0.050);
  EXPECT_DOUBLE_EQ(n.sounded_s, 2.0 + 0.050);  // never later than max-delay
  EXPECT_EQ(n.status, NoteStatus::kWrong);
  EXPECT_EQ(n.cause, perform::MissCause::kTooFast);
  // The hand left fret 1 and is on its way: the finger is over a fret between 1 and 12.
  EXPECT_GE(n.sounded_fret, 1);
  EXPECT_LT(n.sounded_fret, 12);
  EXPECT_EQ(n.sounded_pitch, board.pitch(1, n.sounded_fret));
  EXPECT_NE(n.sounded_pitch, 76);
  EXPECT_GT(n.fingertip_error_mm, 10.0);
  const SoundEvent* pluck = find_kind(ev, SoundKind::kPluck);
  ASSERT_NE(pluck, nullptr);
  EXPECT_EQ(pluck->pitch, n.sounded_pitch);  // the synth gets what the hand did, not the key
  EXPECT_DOUBLE_EQ(pluck->time_s, 2.050);
  // The wrong fret matches the hand's path at the deadline, the finger stretched toward its fret.
  const double y = hands.hand_y_mm(2.050) + hands.options().limits.finger_reach_mm + board.press_point(1, 12).y -
                   board.fret_y_mm(12);
  EXPECT_GE(board.fret_y_mm(n.sounded_fret), y);
  EXPECT_LT(board.fret_y_mm(n.sounded_fret - 1), y);

  // A note of the same position after the hand has arrived sounds at once.
  ev.count = 0;
  hands.on_note(77, 90, fretted(1, 13, 2, 12), 3.0, n, ev);
  EXPECT_EQ(n.status, NoteStatus::kHit);
  EXPECT_FALSE(n.needs_shift);
  EXPECT_DOUBLE_EQ(n.sounded_s, 3.0);
}

TEST(LiveHands, NoteOffDampsUnlessThePedalHoldsIt) {
  Fretboard board;
  LiveHands hands(board);
  LiveNote n;
  LiveEvents ev;
  fingering::NoteFingering open;
  open.string = 5;
  hands.on_note(45, 80, open, 0.0, n, ev);
  ev.count = 0;
  hands.on_note_off(45, 0.5, ev);
  ASSERT_NE(find_kind(ev, SoundKind::kDamp, 5), nullptr);
  EXPECT_DOUBLE_EQ(find_kind(ev, SoundKind::kDamp, 5)->time_s, 0.5);

  ev.count = 0;
  hands.on_sustain(true, 0.9, ev);
  hands.on_note(45, 80, open, 1.0, n, ev);
  ev.count = 0;
  hands.on_note_off(45, 1.5, ev);
  EXPECT_EQ(ev.count, 0);  // rings on
  hands.on_sustain(false, 3.0, ev);
  ASSERT_NE(find_kind(ev, SoundKind::kDamp, 5), nullptr);
  EXPECT_DOUBLE_EQ(find_kind(ev, SoundKind::kDamp, 5)->time_s, 3.0);
}

TEST(LiveHands, AllNotesOffDampsEveryRingingString) {
  Fretboard board;
  LiveHands hands(board);
  LiveNote n;
  LiveEvents ev;
  fingering::NoteFingering open;
  for (int s : {1, 3, 6}) {
    open.string = s;
    hands.on_note(board.open_pitch(s), 80, open, 0.1 * s, n, ev);
  }
  ev.count = 0;
  hands.all_notes_off(2.0, ev);
  EXPECT_EQ(ev.count, 3);
  for (int s : {1, 3, 6}) EXPECT_NE(find_kind(ev, SoundKind::kDamp, s), nullptr);
  ev.count = 0;
  hands.all_notes_off(2.5, ev);  // nothing left
  EXPECT_EQ(ev.count, 0);
}

TEST(LiveHands, AFirstPositionMelodyThroughTheLiveFingererIsAllImmediateHits) {
  Fretboard board;
  fingering::LiveFingerer fingerer(board);
  LiveHands hands(board);
  LiveNote n;
  LiveEvents ev;
  const int melody[] = {60, 62, 64, 65, 67, 65, 64, 62, 60, 59, 57, 55};
  double t = 0.0;
  for (int p : melody) {
    const fingering::NoteFingering f = fingerer.on_note(p, t, 90);
    hands.on_note(p, 90, f, t, n, ev);
    EXPECT_EQ(n.status, NoteStatus::kHit) << p;
    EXPECT_EQ(n.sounded_pitch, p);
    EXPECT_DOUBLE_EQ(n.sounded_s, t) << p << " needed a shift to position " << f.hand_position;
    t += 0.2;
    fingerer.on_note_off(p, t - 0.02);
    hands.on_note_off(p, t - 0.02, ev);
  }
}

TEST(LiveHands, AnOutOfRangeNoteIsMissedAndSoundsNothing) {
  Fretboard board;
  LiveHands hands(board);
  LiveNote n;
  LiveEvents ev;
  fingering::NoteFingering none;
  none.fret = -1;
  hands.on_note(20, 80, none, 0.0, n, ev);
  EXPECT_EQ(n.status, NoteStatus::kMissed);
  EXPECT_EQ(ev.count, 0);
}
