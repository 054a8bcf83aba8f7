// One keyboard's messages into sound, for `guitarist live`: each MIDI channel message is fingered
// (fingering::LiveFingerer: no future notes), played by the live hands (LiveHands: when and what it
// sounds) and entered in the ledger (LiveLedger). Plain logic, no threads, devices or clocks: the
// performer thread calls on_message for each message popped from the MIDI queue, a test feeds it
// bytes. No allocation per message unless a report is kept. One thread. The fingering is told what
// the hands can press in time (LiveHands::reach); a chord is re-solved as its notes come, those that
// sounded kept; the keys of one instant wait for on_time to pass it and are decided together
// (LiveHandsOptions::same_instant_chords), a chord no hand holds in time then played as its keys
// came. A chord whose hand must move stays open until its fingers can press: its later keys (a
// keyboard's chord comes over a few ms) are voiced with it (revoice_until_pressed). Where the same
// three events led to a chord before, its keys wait for the rest of it, as long as they took then
// (expect_chords). With LiveHandsOptions::gather_s a chord whose hand must move waits for its other
// notes. on_time plays what waited. In rests the hand sets off toward where the same phrase went
// before. Chords are voiced as a guitarist voices them (fingering::HandrixOptions::live_as_played).
#pragma once

#include <array>
#include <cstdint>

#include "gtr/core/guitar.h"
#include "gtr/fingering/handrix.h"
#include "gtr/perform/live_hands.h"
#include "gtr/perform/live_ledger.h"

namespace gtr::perform {

class LivePerformer {
 public:
  // `transpose`: keys outside the guitar's range are moved by octaves into it (--out-of-range
  // transpose); otherwise the fingerer finds them no string. `keep_report`: the ledger keeps the
  // notes and events for a report. `board` must outlive this object.
  LivePerformer(const Fretboard& board, const fingering::HandrixOptions& fingering, const LiveHandsOptions& hands,
                bool transpose, bool keep_report);

  // What one call decided: the notes played (a chord gathered over LiveHandsOptions::gather_s is
  // played at once, so one call may play several notes, or none) and their sound events (a delayed
  // pluck may come after the immediate events of later notes).
  struct Step {
    int note_count = 0;
    std::array<LiveNote, fingering::LiveFingerer::kMaxChordKeys + 1> notes{};  // a gathered chord and the note after it
    LiveEvents events;
  };
  // A MIDI channel message (status with its channel in the low nibble, two data bytes) at `t_s` on
  // the stream clock (non-decreasing): note-on (velocity 0: note-off), note-off, CC 64 (the sustain
  // pedal), CC 120/123 (all sound / notes off). Anything else does nothing.
  void on_message(std::uint8_t status, std::uint8_t data1, std::uint8_t data2, double t_s, Step& out);

  // The clock has reached `t_s` with no message: plays what was waiting for it (a gathered chord
  // whose window closed). The performer loop calls it every pass; a simulated clock at
  // next_deadline_s(). What it decides does not depend on how often it is called.
  void on_time(double t_s, Step& out);
  // When on_time next has something to do (+inf: nothing waits).
  double next_deadline_s() const;

  const LiveHands& hands() const { return hands_; }
  LiveLedger& ledger() { return ledger_; }
  const LiveLedger& ledger() const { return ledger_; }
  std::uint64_t transposed() const { return transposed_; }  // note-ons moved by octaves

 private:
  // A note-on that needs the hand to move waits up to LiveHandsOptions::gather_s for the rest of
  // its chord (the hand already moving toward its first note's place); then the chord is played as
  // the fingering last re-solved it.
  struct Waiting {
    int key = 0, pitch = 0, velocity = 0;
    double t_s = 0.0;
  };
  void note_on(int key, int pitch, int velocity, double t_s, Step& out);
  // At wait_until_s_ (its instant, its window's end or its press): plays the waiting keys, or
  // (not `now`, revoice_until_pressed) sets the hand off toward a chord it cannot press at once
  // and waits for that press (start_pressing).
  void play_waiting(Step& out, bool now);
  bool start_pressing(Step& out);
  // A message at `t_s` plays the chord whose window closed before it (one at its window's end
  // joins). The performer loop gives every message it pops in one pass the same time (the stream
  // clock of the pass before, live_loop.cpp), so a burst of keys is one instant.
  void play_due(double t_s, Step& out) {
    while (waiting_ > 0 && wait_until_s_ < t_s) play_waiting(out, false);
  }
  LiveNote& next_note(Step& out) { return out.notes[static_cast<std::size_t>(out.note_count++)]; }
  // Chord note k played by the hands (from `start_s`, -1: at once); a unison copy takes its first
  // note's outcome (LiveFingerer::chord_lead) and sounds no stroke of its own.
  void play(int k, int pitch, int velocity, const fingering::NoteFingering& f, double t, LiveNote& note, Step& out,
            double start_s);

  // Where the hand went after the same three events the last time (the piece's own repetitions: a
  // phrase played again goes where it went before). Keyed by the pitch sets of the last three
  // events; a fixed table, the newest kept. When the hand is free (no stopped string sounding) and
  // that place is too far to reach in time once the key comes, the hand sets off toward it.
  // live_sweep (hit %, all 60 files / without avrv356p): none 97.74 / 99.356; keyed by the last
  // two events 97.91 / 99.280; by three 97.94 / 99.337; by three, moving only where the hand would
  // be too late 97.93 / 99.347; trusting only a context seen to lead to the same place twice
  // 97.78 / 99.357.
  // A register predictor beside it, where the memory has no idea (the hand toward an exponential
  // average of the stopped notes' positions, weight w, or toward the trend of the last two
  // positions), with keys of one instant decided together (hit %, all files / first 45 s): none
  // 98.07 / 98.61; w 0.1 98.08 / 98.52; w 0.3 98.06 / 98.53; w 0.6 98.07 / 98.56; the trend
  // 97.67 / 98.26. Not kept: only the piece's own repetitions win.
  struct Memory {
    static constexpr std::size_t kSlots = 4096;
    std::array<std::uint64_t, kSlots> key{};
    std::array<std::int8_t, kSlots> position{};
    // What the event after the same context was: its key count, its first key's pitch and how
    // long its keys took to come (a keyboard's chord arrives over a few ms).
    std::array<std::uint64_t, kSlots> shape_key{};
    std::array<std::int8_t, kSlots> shape_keys{};
    std::array<std::int8_t, kSlots> shape_first{};
    std::array<float, kSlots> shape_span_s{};
    std::array<float, kSlots> shape_gap_s{};  // from its first key to its second
    std::uint64_t prev2 = 0, prev = 0,
                  cur = 0;         // pitch-set hashes of the two events before and the current one (0: none)
    std::uint64_t learn_key = 0;   // the context the current event's position is to be stored under
    std::uint64_t event_key = 0;   // the current event's context (its shape is stored under it)
    std::uint64_t event_key2 = 0;  // a shorter one: the event before and this one's first key
    bool loose = false;            // LiveHandsOptions::expect_after_one_event: event_key2 too
    int event_keys = 0, event_first = -1;
    double event_first_s = 0.0, event_last_s = 0.0, event_second_s = 0.0;
    static std::uint64_t context(std::uint64_t a, std::uint64_t b) {
      return (a * 0x9E3779B97F4A7C15ull) ^ (b + 0x632BE59BD9B4E019ull);
    }
    void new_event(double t_s);
    void add_pitch(int pitch, double t_s);
    void played_at(int hand_position);  // the current event's first stopped note's hand position
    int predict() const;                // where the next event is likely played (0: no idea)
    // The current event's keys as they came after its context the last time, when it began with
    // the same key and had more than one: how many, over how long. False: no such chord known.
    bool expect(int& keys, double& span_s) const;
  };
  void anticipate(double t_s, Step& out);  // the hand is free: toward Memory::predict

  const Fretboard* board_;
  fingering::LiveFingerer fingerer_;
  LiveHands hands_;
  LiveLedger ledger_;
  bool transpose_;
  std::array<int, 128> sounding_pitch_{};  // fingered pitch per key (after transposing), -1 none
  std::uint64_t transposed_ = 0;
  std::array<Waiting, fingering::LiveFingerer::kMaxChordKeys> waiting_notes_{};
  std::array<LiveNote, fingering::LiveFingerer::kMaxChordKeys> chord_notes_{};  // the current chord's, as played
  int waiting_ = 0;
  double wait_until_s_ = 0.0;
  double gather_s_ = 0.0;
  bool same_instant_ = true;  // LiveHandsOptions::same_instant_chords
  bool revoice_ = true;       // LiveHandsOptions::revoice_until_pressed
  bool gathered_ = false;     // the waiting chord waits for its gather window (gather_s)
  bool set_off_ = false;
  double press_until_s_ = 0.0;
  bool expect_ = true;     // LiveHandsOptions::expect_chords
  bool pressing_ = false;  // the waiting chord's hand is on its way: it waits for the press
  fingering::LiveReach reach_;
  Memory memory_;  // the hands' state handed to the fingering at each note-on
};

}  // namespace gtr::perform
