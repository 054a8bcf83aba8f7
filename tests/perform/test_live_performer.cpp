// perform::LivePerformer: MIDI bytes -> the live fingering -> the live hands -> sound events and the
// ledger, without a device or a thread (what `guitarist live`'s performer loop does per message).
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <vector>

#include "gtr/midi/smf_reader.h"
#include "gtr/perform/live_performer.h"
#include "shared_data.h"

namespace gtr::perform {
namespace {

int count_kind(const LiveEvents& ev, SoundKind kind) {
  int n = 0;
  for (int i = 0; i < ev.count; ++i) n += ev.items[static_cast<std::size_t>(i)].kind == kind;
  return n;
}

// One message and the clock passing its instant, as the performer loop does (on_message, then
// on_time(now)): a key is played once no other key of its instant can come, and (a chord whose
// hand must move stays open until its fingers can press) once the clock reaches its press. What
// all of these played.
void press(LivePerformer& p, std::uint8_t status, std::uint8_t key, std::uint8_t velocity, double t,
           LivePerformer::Step& step) {
  p.on_message(status, key, velocity, t, step);
  LivePerformer::Step later;
  for (double at = t; at < std::numeric_limits<double>::infinity(); at = p.next_deadline_s()) {
    p.on_time(at, later);
    for (int k = 0; k < later.note_count; ++k)
      step.notes[static_cast<std::size_t>(step.note_count++)] = later.notes[static_cast<std::size_t>(k)];
    for (int i = 0; i < later.events.count; ++i) step.events.add(later.events.items[static_cast<std::size_t>(i)]);
  }
}

TEST(LivePerformer, ANoteOnIsFingeredPlayedAndCountedAndItsNoteOffDampsIt) {
  const Fretboard board;
  LivePerformer p(board, {}, {}, true, false);
  LivePerformer::Step step;
  press(p, 0x90, 64, 100, 1.0, step);  // E4, channel 1
  ASSERT_EQ(step.note_count, 1);
  EXPECT_EQ(step.notes[0].pitch, 64);
  EXPECT_EQ(step.notes[0].status, NoteStatus::kHit);
  EXPECT_EQ(board.pitch(step.notes[0].fingering.string, step.notes[0].fingering.fret), 64);
  ASSERT_EQ(count_kind(step.events, SoundKind::kPluck), 1);
  EXPECT_EQ(p.ledger().counts().notes, 1u);
  EXPECT_EQ(p.ledger().counts().hits, 1u);
  // Velocity 0 is a note-off, on any channel.
  p.on_message(0x93, 64, 0, 1.5, step);
  EXPECT_EQ(step.note_count, 0);
  EXPECT_EQ(count_kind(step.events, SoundKind::kDamp), 1);
  // A second note-off of the same key does nothing.
  p.on_message(0x80, 64, 0, 1.6, step);
  EXPECT_EQ(step.events.count, 0);
}

TEST(LivePerformer, KeysOutOfRangeAreTransposedOnlyWhenAsked) {
  const Fretboard board;
  LivePerformer moved(board, {}, {}, true, false), kept(board, {}, {}, false, false);
  LivePerformer::Step step;
  press(moved, 0x90, board.lowest_pitch() - 12, 90, 0.0, step);
  EXPECT_EQ(step.notes[0].pitch, board.lowest_pitch());
  EXPECT_EQ(step.notes[0].status, NoteStatus::kHit);
  EXPECT_EQ(moved.transposed(), 1u);
  press(kept, 0x90, board.lowest_pitch() - 12, 90, 0.0, step);
  EXPECT_EQ(step.notes[0].status, NoteStatus::kMissed);
  EXPECT_EQ(count_kind(step.events, SoundKind::kPluck), 0);
  EXPECT_EQ(kept.transposed(), 0u);
}

TEST(LivePerformer, ThePedalHoldsReleasedNotesAndAllNotesOffDampsEveryString) {
  const Fretboard board;
  LivePerformer p(board, {}, {}, true, false);
  LivePerformer::Step step;
  p.on_message(0xB0, 64, 127, 0.0, step);  // pedal down
  p.on_message(0x90, 64, 90, 0.1, step);
  p.on_message(0x90, 59, 90, 0.1, step);
  p.on_message(0x80, 64, 0, 0.5, step);
  EXPECT_EQ(count_kind(step.events, SoundKind::kDamp), 0);  // held by the pedal
  p.on_message(0xB0, 64, 0, 0.8, step);                     // pedal up: the released note stops
  EXPECT_EQ(count_kind(step.events, SoundKind::kDamp), 1);
  p.on_message(0xB0, 123, 0, 1.0, step);  // all notes off: the one still held
  EXPECT_EQ(count_kind(step.events, SoundKind::kDamp), 1);
  // Its key is free again: its note-off does nothing.
  p.on_message(0x80, 59, 0, 1.1, step);
  EXPECT_EQ(step.events.count, 0);
}

TEST(LivePerformer, TheLedgerWritesAskedAgainstSoundedAsThePerformReport) {
  const Fretboard board;
  LivePerformer p(board, {}, {}, true, true);
  LivePerformer::Step step;
  press(p, 0x90, 64, 90, 0.0, step);
  for (int i = 0; i < step.events.count; ++i) p.ledger().sounded(step.events.items[static_cast<std::size_t>(i)]);
  p.on_message(0x80, 64, 0, 0.4, step);
  const auto path = std::filesystem::temp_directory_path() / "gtr_live_performer_report.json";
  p.ledger().write(path.string(), 1.0);
  std::ifstream in(path);
  const auto j = nlohmann::json::parse(std::string(std::istreambuf_iterator<char>(in), {}));
  std::filesystem::remove(path);
  EXPECT_EQ(j["fingering"], "live");
  ASSERT_EQ(j["notes"].size(), 1u);
  EXPECT_EQ(j["notes"][0]["pitch"], 64);
  EXPECT_EQ(j["notes"][0]["status"], "hit");
  EXPECT_FALSE(j["notes"][0]["sounded_onset_s"].is_null());
  EXPECT_EQ(j["summary"]["hit"], 1);
}

// Plays one message (a chord's notes may come back later, from on_time) and collects what it played.
struct Played {
  std::vector<LiveNote> notes;
  std::vector<SoundEvent> events;
  void take(const LivePerformer::Step& st) {
    for (int k = 0; k < st.note_count; ++k) notes.push_back(st.notes[static_cast<std::size_t>(k)]);
    for (int i = 0; i < st.events.count; ++i) events.push_back(st.events.items[static_cast<std::size_t>(i)]);
  }
};

TEST(LivePerformer, ANoteReachableFromWhereTheHandIsDoesNotShiftIt) {
  const Fretboard board;
  LivePerformer p(board, {}, {}, true, false);
  LivePerformer::Step step;
  press(p, 0x90, 81, 90, 0.0, step);  // A5: string 1 fret 17 only; the hand goes there
  ASSERT_EQ(step.note_count, 1);
  const int hp = p.hands().hand_position();
  ASSERT_GE(hp, 13);
  p.on_message(0x80, 81, 0, 0.2, step);
  // A falling line the hand covers where it is (E5 also at fret 12 of string 1, D5 at 10): every
  // note at once, no shift, each a hit, 150 ms apart (too quick for any shift in time).
  double t = 0.25;
  for (int pitch : {79, 77, 76, 74, 76, 77}) {
    press(p, 0x90, static_cast<std::uint8_t>(pitch), 90, t, step);
    ASSERT_EQ(step.note_count, 1);
    const LiveNote& n = step.notes[0];
    EXPECT_FALSE(n.needs_shift) << pitch;
    EXPECT_EQ(n.status, NoteStatus::kHit) << pitch;
    EXPECT_DOUBLE_EQ(n.sounded_s, t) << pitch;
    EXPECT_EQ(p.hands().hand_position(), hp) << pitch;
    p.on_message(0x80, static_cast<std::uint8_t>(pitch), 0, t + 0.14, step);
    t += 0.15;
  }
}

TEST(LivePerformer, AChordArrivingOver5msGetsOneShapePlayedWhenItsWindowCloses) {
  const Fretboard board;
  LiveHandsOptions ho;
  ho.gather_s = 0.006;
  LivePerformer p(board, {}, ho, true, false);
  LivePerformer::Step step;
  p.on_message(0x90, 81, 90, 0.0, step);  // the hand high on the neck
  p.on_message(0x80, 81, 0, 0.5, step);
  // C major from the bass up, one key every 1.25 ms: the hand must come down for it.
  const int chord[] = {48, 52, 55, 60, 64};
  for (int k = 0; k < 5; ++k) {
    p.on_message(0x90, static_cast<std::uint8_t>(chord[k]), 90, 1.0 + 0.00125 * k, step);
    EXPECT_EQ(step.note_count, 0) << "note " << k << " played before its chord was whole";
  }
  EXPECT_DOUBLE_EQ(p.next_deadline_s(), 1.006);
  p.on_time(1.004, step);  // not yet
  EXPECT_EQ(step.note_count, 0);
  p.on_time(1.010, step);
  ASSERT_EQ(step.note_count, 5);
  std::set<int> strings;
  for (int k = 0; k < 5; ++k) {
    const LiveNote& n = step.notes[static_cast<std::size_t>(k)];
    EXPECT_EQ(n.pitch, chord[k]);
    EXPECT_DOUBLE_EQ(n.asked_s, 1.0 + 0.00125 * k);
    EXPECT_EQ(board.pitch(n.fingering.string, n.fingering.fret), chord[k]);
    EXPECT_TRUE(strings.insert(n.fingering.string).second) << "two notes of the chord on string " << n.fingering.string;
    EXPECT_GE(n.sounded_s, 1.006);  // not before the window closed
    EXPECT_LE(n.sounded_s, n.asked_s + ho.max_delay_s + 1e-9);
    if (n.fingering.fret > 0) {
      EXPECT_EQ(n.fingering.hand_position, p.hands().hand_position());
    }
  }
  EXPECT_EQ(p.next_deadline_s(), std::numeric_limits<double>::infinity());
  // The same chord struck at once is given the same shape.
  LivePerformer q(board, {}, ho, true, false);
  q.on_message(0x90, 81, 90, 0.0, step);
  q.on_message(0x80, 81, 0, 0.5, step);
  for (int k = 0; k < 5; ++k) q.on_message(0x90, static_cast<std::uint8_t>(chord[k]), 90, 1.0, step);
  q.on_time(1.010, step);
  ASSERT_EQ(step.note_count, 5);
  Played spread;
  LivePerformer r(board, {}, ho, true, false);
  r.on_message(0x90, 81, 90, 0.0, step);
  r.on_message(0x80, 81, 0, 0.5, step);
  for (int k = 0; k < 5; ++k) r.on_message(0x90, static_cast<std::uint8_t>(chord[k]), 90, 1.0 + 0.00125 * k, step);
  r.on_time(1.010, step);
  spread.take(step);
  ASSERT_EQ(spread.notes.size(), 5u);
  for (std::size_t k = 0; k < 5; ++k) {
    EXPECT_EQ(step.notes[k].fingering.string, spread.notes[k].fingering.string);
    EXPECT_EQ(step.notes[k].fingering.fret, spread.notes[k].fingering.fret);
  }
}

TEST(LivePerformer, WithoutAWindowAChordsFirstNoteSoundsAtOnceAndTheRestFitAroundIt) {
  const Fretboard board;
  LivePerformer p(board, {}, {}, true, false);
  LivePerformer::Step step;
  std::set<int> strings;
  for (int pitch : {48, 52, 55, 60, 64}) {
    press(p, 0x90, static_cast<std::uint8_t>(pitch), 90, 1.0 + 0.001 * static_cast<double>(strings.size()), step);
    ASSERT_EQ(step.note_count, 1);
    EXPECT_TRUE(strings.insert(step.notes[0].fingering.string).second) << pitch;
    EXPECT_EQ(step.notes[0].status, NoteStatus::kHit) << pitch;
  }
}

TEST(LivePerformer, ASimulatedClockAndTheRealTimeLoopsPollingGiveTheSameEvents) {
  const Fretboard board;
  LiveHandsOptions ho;
  ho.gather_s = 0.005;
  // A phrase with jumps (so chords wait), spread chords, held notes and the pedal.
  struct M {
    double t;
    std::uint8_t status, key, vel;
  };
  std::vector<M> msgs;
  double t = 0.0;
  const int phrase[][3] = {{81, 0, 0}, {48, 55, 64}, {76, 0, 0}, {45, 57, 64}, {79, 0, 0}, {40, 59, 67}, {71, 74, 0}};
  for (const auto& ev : phrase) {
    for (int k = 0; k < 3 && (k == 0 || ev[k] > 0); ++k)
      msgs.push_back({t + 0.0015 * k, 0x90, static_cast<std::uint8_t>(ev[k]), 90});
    for (int k = 0; k < 3 && (k == 0 || ev[k] > 0); ++k)
      msgs.push_back({t + 0.21, 0x80, static_cast<std::uint8_t>(ev[k]), 0});
    t += 0.25;
  }
  msgs.push_back({t, 0xB0, 64, 127});
  msgs.push_back({t + 0.01, 0x90, 50, 80});
  msgs.push_back({t + 0.1, 0x80, 50, 0});
  msgs.push_back({t + 0.3, 0xB0, 64, 0});
  LivePerformer sim(board, {}, ho, true, false), rt(board, {}, ho, true, false);
  LivePerformer::Step step;
  Played a, b;
  for (const M& m : msgs) {  // simulated: on_time only where something is due
    while (sim.next_deadline_s() <= m.t) sim.on_time(sim.next_deadline_s(), step), a.take(step);
    sim.on_message(m.status, m.key, m.vel, m.t, step);
    a.take(step);
  }
  sim.on_time(1e9, step);
  a.take(step);
  std::size_t i = 0;  // real time: a pass every 0.2 ms pops what has come, then on_time(now)
  for (double now = 0.0; now < t + 1.0; now += 0.0002) {
    while (i < msgs.size() && msgs[i].t <= now)
      rt.on_message(msgs[i].status, msgs[i].key, msgs[i].vel, msgs[i].t, step), b.take(step), ++i;
    rt.on_time(now, step);
    b.take(step);
  }
  ASSERT_EQ(a.notes.size(), b.notes.size());
  ASSERT_EQ(a.events.size(), b.events.size());
  EXPECT_GT(a.notes.size(), 10u);
  for (std::size_t k = 0; k < a.notes.size(); ++k) {
    EXPECT_EQ(a.notes[k].pitch, b.notes[k].pitch) << k;
    EXPECT_EQ(a.notes[k].fingering.string, b.notes[k].fingering.string) << k;
    EXPECT_DOUBLE_EQ(a.notes[k].sounded_s, b.notes[k].sounded_s) << k;
  }
  for (std::size_t k = 0; k < a.events.size(); ++k) {
    EXPECT_DOUBLE_EQ(a.events[k].time_s, b.events[k].time_s) << k;
    EXPECT_EQ(a.events[k].string, b.events[k].string) << k;
    EXPECT_EQ(a.events[k].pitch, b.events[k].pitch) << k;
    EXPECT_EQ(a.events[k].kind, b.events[k].kind) << k;
  }
}

TEST(LivePerformer, APhrasePlayedAgainFindsTheHandAlreadyWhereItWentBefore) {
  const Fretboard board;
  LivePerformer p(board, {}, {}, true, false);
  LivePerformer::Step step;
  // F2 G2 Ab2 on the sixth string, a rest, then A5 (string 1 fret 17 only): too far a jump for the
  // hand once the key comes. Played twice.
  std::vector<LiveNote> jumps;
  double t = 0.0;
  for (int pass = 0; pass < 2; ++pass) {
    for (int pitch : {41, 43, 44}) {
      press(p, 0x90, static_cast<std::uint8_t>(pitch), 90, t, step);
      p.on_message(0x80, static_cast<std::uint8_t>(pitch), 0, t + 0.2, step);
      t += 0.25;
    }
    t += 0.3;  // the rest: time enough for the shift, if the hand sets off at its start
    press(p, 0x90, 81, 90, t, step);
    ASSERT_EQ(step.note_count, 1);
    jumps.push_back(step.notes[0]);
    p.on_message(0x80, 81, 0, t + 0.2, step);
    t += 0.6;
  }
  EXPECT_EQ(jumps[0].status, NoteStatus::kWrong);  // the first time nothing says where it goes
  EXPECT_EQ(jumps[0].cause, MissCause::kTooFast);
  EXPECT_EQ(jumps[1].status, NoteStatus::kHit);  // the second time the hand went in the rest
  EXPECT_LT(jumps[1].sounded_s - jumps[1].asked_s, 0.010);
}

TEST(LivePerformer, AJumpNoHandMakesInTimeIsAWrongNoteCalledTooFast) {
  const Fretboard board;
  LivePerformer p(board, {}, {}, true, false);
  LivePerformer::Step step;
  press(p, 0x90, 81, 90, 0.0, step);  // string 1 fret 17
  p.on_message(0x80, 81, 0, 0.2, step);
  press(p, 0x90, 41, 90, 0.25, step);  // F2: string 6 fret 1 only
  ASSERT_EQ(step.note_count, 1);
  EXPECT_TRUE(step.notes[0].needs_shift);
  EXPECT_EQ(step.notes[0].status, NoteStatus::kWrong);
  EXPECT_EQ(step.notes[0].cause, MissCause::kTooFast);
  EXPECT_DOUBLE_EQ(step.notes[0].sounded_s, 0.25 + 0.050);
  EXPECT_EQ(p.ledger().counts().wrong, 1u);
}

TEST(LivePerformer, AUnisonDoublingIsPlayedOnceOnOneStringAndSharesItsNotesOutcome) {
  const Fretboard board;
  LivePerformer p(board, {}, {}, true, false);
  LivePerformer::Step step;
  p.on_message(0x90, 60, 90, 1.0, step);  // C4
  p.on_message(0x91, 60, 80, 1.0, step);  // C4 again on another channel: the same chord
  p.on_time(1.0, step);
  ASSERT_EQ(step.note_count, 2);
  const LiveNote& first = step.notes[0];
  EXPECT_FALSE(first.unison_copy);
  EXPECT_TRUE(step.notes[1].unison_copy);
  EXPECT_EQ(step.notes[1].fingering.string, first.fingering.string);
  EXPECT_EQ(step.notes[1].fingering.fret, first.fingering.fret);
  EXPECT_EQ(step.notes[1].status, first.status);
  EXPECT_EQ(step.events.count, 1);  // one stroke, nothing damped
  EXPECT_EQ(p.ledger().counts().hits, 2u);
}

TEST(LivePerformer, AChordNoteNoHandHoldsWithTheNotesSoundedIsLeftOutNamingWhy) {
  const Fretboard board;
  LiveHandsOptions one_by_one;
  one_by_one.same_instant_chords = false;
  for (const LiveHandsOptions& ho : {LiveHandsOptions{}, one_by_one}) {
    LivePerformer p(board, {}, ho, true, false);
    LivePerformer::Step step;
    press(p, 0x90, 48, 90, 1.0, step);  // C3, low on the neck
    ASSERT_EQ(step.note_count, 1);
    ASSERT_EQ(step.notes[0].status, NoteStatus::kHit);
    ASSERT_GT(step.notes[0].fingering.fret, 0);
    press(p, 0x90, 84, 90, 1.0, step);  // C6 in its chord: string 1 fret 20 only, no hand spans it with C3
    ASSERT_EQ(step.note_count, 1);
    EXPECT_EQ(step.notes[0].status, NoteStatus::kMissed);
    EXPECT_EQ(step.notes[0].cause, MissCause::kSpan);
    EXPECT_EQ(step.notes[0].fingering.unplayable, fingering::Unplayable::kSpan);
    EXPECT_EQ(step.events.count, 0);  // not plucked; C3 not lifted
    EXPECT_EQ(p.ledger().counts().missed, 1u);
    EXPECT_EQ(p.ledger().counts().hits, 1u);
  }
}

TEST(LivePerformer, ANoteSoundedTooLateDoesNotHoldItsChordWhereItWasAsked) {
  const Fretboard board;
  LivePerformer p(board, {}, {}, true, false);
  LivePerformer::Step step;
  press(p, 0x90, 41, 90, 0.0, step);  // F2: string 6 fret 1, the hand in the first position
  p.on_message(0x80, 41, 0, 0.2, step);
  p.on_message(0x90, 84, 90, 0.25, step);  // C6: string 1 fret 20 only: no hand gets there in 50 ms
  p.on_message(0x90, 64, 90, 0.25, step);  // E4 in the same chord
  p.on_time(0.25, step);
  ASSERT_EQ(step.note_count, 2);
  EXPECT_EQ(step.notes[0].status, NoteStatus::kWrong);
  EXPECT_EQ(step.notes[0].cause, MissCause::kTooFast);
  EXPECT_EQ(step.notes[1].status, NoteStatus::kHit);  // played where the hand reaches
  EXPECT_NE(step.notes[1].fingering.string, 1);       // C6 took string 1
  EXPECT_LT(step.notes[1].fingering.hand_position, 10);
}

TEST(LivePerformer, KeysOfOneInstantAreOneChordWithOneShape) {
  const Fretboard board;
  LiveHandsOptions one_by_one;
  one_by_one.same_instant_chords = false;
  // F#4 C4 A3 from the top down, as a file lists them (aguado lesson 15 at 8.57 s).
  const int chord[] = {66, 60, 57};
  std::vector<NoteStatus> together, apart;
  for (const LiveHandsOptions& ho : {LiveHandsOptions{}, one_by_one}) {
    LivePerformer p(board, {}, ho, true, false);
    LivePerformer::Step step;
    press(p, 0x90, 50, 90, 0.0, step);  // D3 open: the hand in the first position
    p.on_message(0x80, 50, 0, 0.4, step);
    Played got;
    for (int pitch : chord) p.on_message(0x90, static_cast<std::uint8_t>(pitch), 90, 0.43, step), got.take(step);
    p.on_time(0.43, step);
    got.take(step);
    ASSERT_EQ(got.notes.size(), 3u);
    auto& out = ho.same_instant_chords ? together : apart;
    std::set<int> strings;
    for (const LiveNote& n : got.notes) {
      out.push_back(n.status);
      if (n.fingering.fret >= 0) {
        EXPECT_TRUE(strings.insert(n.fingering.string).second);
      }
    }
  }
  for (NoteStatus st : together) EXPECT_EQ(st, NoteStatus::kHit);
  EXPECT_NE(apart, together) << "one by one, the first keys leave the last no string the hand holds";
}

TEST(LiveHands, ReachIsZeroWhereTheFingersAreAndPastTheMaxDelayFarAway) {
  const Fretboard board;
  LiveHands hands(board);
  fingering::LiveReach r;
  hands.reach(0.0, r);
  EXPECT_EQ(r.hand_position, 0);  // unplaced: anywhere at once
  for (int c = 1; c < fingering::LiveReach::kPositions; ++c) EXPECT_EQ(r.delay(c), 0.0);
  LiveNote n;
  LiveEvents ev;
  fingering::NoteFingering f;
  f.string = 1, f.fret = 3, f.finger = 1, f.hand_position = 3;
  hands.on_note(67, 90, f, 0.0, n, ev);
  hands.reach(1.0, r);
  EXPECT_EQ(r.hand_position, 3);
  EXPECT_EQ(r.delay(3), 0.0);
  EXPECT_GT(r.delay(4), 0.0);            // one fret up: a short shift, the finger stretching
  EXPECT_LT(r.delay(4), r.max_delay_s);  // ... in time
  EXPECT_GT(r.delay(12), r.max_delay_s);
  EXPECT_GT(r.delay(12), r.delay(8));
}

struct Msg {
  double t;
  std::uint8_t status, key, velocity;
};

// The messages as live_sweep plays them: the clock stops at every deadline before a message, then
// the message; at the end the clock runs out.
Played play_all(LivePerformer& p, std::vector<Msg> msgs) {
  std::stable_sort(msgs.begin(), msgs.end(), [](const Msg& a, const Msg& b) {
    return a.t != b.t ? a.t < b.t : (a.status & 0xF0) == 0x80 && (b.status & 0xF0) != 0x80;  // offs first
  });
  Played got;
  LivePerformer::Step step;
  for (const Msg& m : msgs) {
    while (p.next_deadline_s() <= m.t) p.on_time(p.next_deadline_s(), step), got.take(step);
    p.on_message(m.status, m.key, m.velocity, m.t, step);
    got.take(step);
  }
  p.on_time(std::numeric_limits<double>::infinity(), step);
  got.take(step);
  return got;
}

// The keys of `chord` struck from `t` over `spread_s` (the k-th of n at k/(n-1) of it), released
// `hold_s` later.
void strike(std::vector<Msg>& msgs, const std::vector<int>& chord, double t, double spread_s, double hold_s = 0.4) {
  const double n = static_cast<double>(chord.size());
  for (std::size_t k = 0; k < chord.size(); ++k)
    msgs.push_back({t + (n > 1 ? spread_s * static_cast<double>(k) / (n - 1.0) : 0.0), 0x90,
                    static_cast<std::uint8_t>(chord[k]), 90});
  for (int pitch : chord) msgs.push_back({t + hold_s, 0x80, static_cast<std::uint8_t>(pitch), 0});
}

TEST(LivePerformer, AChordStruckOver5msStaysOpenUntilItsFingersPressAndGetsOneShape) {
  const Fretboard board;
  // B4 (the hand around the 7th fret), then D major (D3 A3 D4 F#4) from the bass up, struck over
  // 5 ms: its stopped notes need a small shift, so they cannot sound at once, and its keys come
  // meanwhile.
  const std::vector<int> chord = {50, 57, 62, 66};
  auto run = [&](bool revoice, double spread_s) {
    LiveHandsOptions ho;
    ho.revoice_until_pressed = revoice;
    ho.expect_chords = false;
    LivePerformer p(board, {}, ho, true, false);
    std::vector<Msg> msgs;
    strike(msgs, {71}, 0.0, 0.0);
    strike(msgs, chord, 1.0, spread_s);
    Played got = play_all(p, msgs);
    got.notes.erase(got.notes.begin());
    return got.notes;
  };
  const std::vector<LiveNote> at_once = run(true, 0.0), spread = run(true, 0.005), on_arrival = run(false, 0.005);
  ASSERT_EQ(at_once.size(), chord.size());
  ASSERT_EQ(spread.size(), chord.size());
  ASSERT_EQ(on_arrival.size(), chord.size());
  std::set<int> strings, positions, positions_on_arrival;
  for (std::size_t k = 0; k < chord.size(); ++k) {
    const LiveNote& n = spread[k];
    EXPECT_EQ(n.status, NoteStatus::kHit) << chord[k];
    EXPECT_TRUE(strings.insert(n.fingering.string).second) << chord[k];
    // The shape of the chord struck at once, not of its first key.
    EXPECT_EQ(n.fingering.string, at_once[k].fingering.string) << chord[k];
    EXPECT_EQ(n.fingering.fret, at_once[k].fingering.fret) << chord[k];
    EXPECT_LE(n.sounded_s, n.asked_s + 0.050 + 1e-9) << chord[k];
    if (n.fingering.fret > 0) positions.insert(n.fingering.hand_position);
    if (on_arrival[k].fingering.fret > 0) positions_on_arrival.insert(on_arrival[k].fingering.hand_position);
  }
  EXPECT_EQ(positions.size(), 1u);
  // Decided as each key came (revoice_until_pressed off), the first key's place holds the rest.
  EXPECT_NE(positions, positions_on_arrival);
}

TEST(LivePerformer, AChordThePieceLedToBeforeWaitsForItsKeysStruckOver5msAndIsVoicedWhole) {
  GTR_REQUIRE_SHARED(dir, "classtab-midi");
  const std::filesystem::path file = dir / "hvlchoro.mid";
  if (!std::filesystem::exists(file)) GTEST_SKIP() << file << " is absent";
  const Score score = midi::read_smf_file(file.string());
  const Fretboard board;
  // The first 30 s as a keyboard plays them (live_sweep --spread): each chord's keys struck over
  // 5 ms, in the file's order. At 4.091 s and again at 26.591 s (the phrase repeated) comes
  // B3 A3 D#3 F#2: key by key, B3 open and A3 at s3 f2 under the fingers where they are, then the
  // D#3 no longer fits; decided together, the hand goes a fret down and holds all four.
  auto run = [&](bool expect) {
    const double spread_s = 0.005;
    std::vector<const Note*> notes;
    for (const Note& n : score.notes)
      if (n.onset_s < 30.0) notes.push_back(&n);
    std::stable_sort(notes.begin(), notes.end(), [](const Note* x, const Note* y) { return x->onset_s < y->onset_s; });
    std::vector<Msg> msgs;
    for (std::size_t i = 0; i < notes.size();) {
      std::size_t j = i;
      while (j < notes.size() && notes[j]->onset_s - notes[i]->onset_s < 1e-6) ++j;
      for (std::size_t k = i; k < j; ++k) {
        const double on = notes[k]->onset_s +
                          (j - i > 1 ? spread_s * static_cast<double>(k - i) / static_cast<double>(j - i - 1) : 0.0);
        const auto key = static_cast<std::uint8_t>(notes[k]->pitch);
        msgs.push_back({on, 0x90, key, static_cast<std::uint8_t>(std::clamp(notes[k]->velocity, 1, 127))});
        msgs.push_back({std::max(on, notes[k]->onset_s + notes[k]->duration_s), 0x80, key, 0});
      }
      i = j;
    }
    LiveHandsOptions ho;
    ho.expect_chords = expect;
    LivePerformer p(board, {}, ho, true, false);
    return play_all(p, msgs).notes;
  };
  auto chord_at = [](const std::vector<LiveNote>& notes, double t) {
    std::vector<LiveNote> out;
    for (const LiveNote& n : notes)
      if (n.asked_s > t - 0.001 && n.asked_s < t + 0.006) out.push_back(n);  // (t to the ms)
    return out;
  };
  auto hits = [](const std::vector<LiveNote>& notes) {
    int h = 0;
    for (const LiveNote& n : notes) h += n.status == NoteStatus::kHit;
    return h;
  };
  const std::vector<LiveNote> expecting = run(true), key_by_key = run(false);
  ASSERT_EQ(expecting.size(), key_by_key.size());
  const std::vector<LiveNote> first = chord_at(expecting, 4.091), again = chord_at(expecting, 26.591),
                              again_key_by_key = chord_at(key_by_key, 26.591);
  ASSERT_EQ(first.size(), 4u);
  ASSERT_EQ(again.size(), 4u);
  ASSERT_EQ(again_key_by_key.size(), 4u);
  EXPECT_LT(hits(first), 4) << "the first time nothing says a chord is coming: key by key";
  EXPECT_LT(hits(again_key_by_key), 4) << "without expect_chords the second time is key by key too";
  std::set<int> strings, positions;
  for (const LiveNote& n : again) {
    EXPECT_EQ(n.status, NoteStatus::kHit) << n.pitch;
    EXPECT_TRUE(strings.insert(n.fingering.string).second) << n.pitch;
    if (n.fingering.fret > 0) positions.insert(n.fingering.hand_position);
    // Decided once its last key came, sounded within the max delay of its own key.
    EXPECT_GE(n.sounded_s, again.back().asked_s - 1e-9) << n.pitch;
    EXPECT_LE(n.sounded_s, n.asked_s + 0.050 + 1e-9) << n.pitch;
  }
  EXPECT_EQ(positions.size(), 1u) << "one shape";
  EXPECT_GT(hits(expecting), hits(key_by_key));
}

}  // namespace
}  // namespace gtr::perform
