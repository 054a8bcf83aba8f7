// Private: the Handrix cost model shared by the window, global and live modes. Tables are built
// once per (fretboard, hand); every query afterwards is a lookup and never allocates.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "gtr/core/guitar.h"
#include "gtr/core/score.h"
#include "gtr/fingering/handrix.h"

namespace gtr::fingering::detail {

inline constexpr int kMaxChord = kStrings;  // at most one note per string
inline constexpr int kFingers = 4;

// One way to put the notes of an event on strings (index k = k-th note of the event).
struct Voicing {
  int n = 0;
  std::array<std::int8_t, kMaxChord> string{};  // 1..6
  std::array<std::int8_t, kMaxChord> fret{};    // 0 = open
  std::uint8_t string_mask = 0;                 // bit s-1 set for every string used
  int fmin = 0, fmax = 0;                       // lowest and highest stopped fret (0 if none)
  int fretted = 0;                              // notes that need a left finger
  bool holdable = true;                         // stopped notes fit in the hand's span
  bool doubled = false;                         // two notes forced onto one string
};

// resolveFingers' answer for one voicing at one hand position.
struct Fingered {
  std::array<std::int8_t, kMaxChord> finger{};  // per event note: 0 open, 1..4
  bool barre = false;
  double cost = 0.0;  // finger costs + press/barre/open costs + position (height) cost
};

// Where each finger is down: spot = (string << 5) | fret, or -1 when lifted.
using FingerSpots = std::array<std::int16_t, kFingers>;
inline std::int16_t spot_code(int string, int fret) { return static_cast<std::int16_t>((string << 5) | fret); }

// The hand between events: what the context costs (shift, finger moves, cut sustains) look at.
struct HandState {
  int c = 0;  // hand position (fret under the index); 0 = not placed yet
  FingerSpots spot{-1, -1, -1, -1};
  std::array<double, kStrings + 1> ringing_until_s{};  // per string (1..6): when its note stops
};

class CostModel {
 public:
  CostModel(const Fretboard& board, const HandModel& hand);

  const Fretboard& board() const { return board_; }
  const HandModel& hand() const { return hand_; }
  int positions() const { return positions_; }  // hand positions 1..positions()

  // f_i(c) for finger i (1..4) at position c stopping string s at fret f (> 0).
  double finger_cost(int finger, int c, int string, int fret) const {
    return finger_cost_[index(finger - 1, c, string, fret)];
  }
  double stopped_y_mm(int fret) const { return stopped_y_[static_cast<std::size_t>(fret)]; }
  double hand_y_mm(int c) const { return rest_y_[static_cast<std::size_t>(c)]; }
  double position_cost(int c) const { return position_cost_[static_cast<std::size_t>(c)]; }
  // f_wrist: moving the hand from `from` to `to` (0 = not yet placed: free).
  double shift_cost(int from, int to) const;

  // resolveFingers(c, t) of the design, for one voicing; plus a barre alternative.
  Fingered resolve(int c, const Voicing& v) const;
  // Hand positions worth trying for a voicing (index within reach of all its stopped notes).
  void position_range(const Voicing& v, int& lo, int& hi) const;

  // All voicings of the pitches (in event order), appended to `out`; never empty for pitches in
  // range (a doubled, unholdable fallback if nothing else exists).
  void voicings(const int* pitches, int n, std::vector<Voicing>& out) const;
  // Candidate (string, fret) of one pitch without allocating; returns how many (<= 6).
  int candidates(int pitch, std::array<StringFret, kStrings>& out) const;
  bool holdable(const Voicing& v) const;

 private:
  std::size_t index(int fi, int c, int s, int f) const {
    return ((static_cast<std::size_t>(fi) * static_cast<std::size_t>(positions_ + 1) + static_cast<std::size_t>(c)) *
                (kStrings + 1) +
            static_cast<std::size_t>(s)) *
               static_cast<std::size_t>(max_fret_ + 1) +
           static_cast<std::size_t>(f);
  }

  Fretboard board_;
  HandModel hand_;
  int positions_ = 0, max_fret_ = 0;
  std::vector<double> finger_cost_;    // [finger][c][string][fret]
  std::vector<double> stopped_y_;      // [fret] y of the press point (mm from the nut)
  std::vector<double> rest_y_;         // [c] y of the index finger's rest point
  std::vector<double> position_cost_;  // [c]
};

// One way to play an event: a voicing at a hand position, its fingers and costs.
struct Option {
  Voicing v;
  Fingered fing;
  int c = 1;
  double cost = 0.0;  // static: resolveFingers + position; + L if not holdable
  FingerSpots spot{-1, -1, -1, -1};  // fingers down after this event
  std::uint8_t rings_mask = 0;       // strings whose note here still sounds at the next event
};

// The events of a score with every option of each. Built once per plan.
struct EventTable {
  std::vector<std::vector<std::size_t>> events;  // note indices per event (score order)
  std::vector<double> onset_s;                    // per event
  std::vector<std::vector<Option>> options;       // per event, sorted by hand position c
  std::vector<std::uint32_t> c_start;             // [event * (C + 2) + c]: first option with position >= c
  // [event][c] what the event costs if the hand has stayed at c since the start: each event
  // played by its best option at c given the strings still ringing and fingers still down from
  // the events before it, also at c. The window mode's look-ahead cost (a shape held at c).
  std::vector<double> held_at;  // [event * (C + 1) + c], infinity where c cannot play the event
  int positions = 0;            // C
  double held(std::size_t e, int c) const {
    return held_at[e * static_cast<std::size_t>(positions + 1) + static_cast<std::size_t>(c)];
  }
};

EventTable build_event_table(const Score& score, const CostModel& model, double chord_tolerance_s);

// Context cost of playing option `o` at time `onset_s` from hand state `h`: f_wrist (shift), fingers
// that must move, and notes still sounding that a new note on their string would cut.
double context_cost(const CostModel& model, const HandState& h, const Option& o, double onset_s);
// The hand after playing `o` (notes of the event `notes`, for their durations).
void advance(HandState& h, const Option& o, const Score& score, const std::vector<std::size_t>& notes);

// Writes the option chosen for event e into the plan (string, fret, finger, position, barre, cost).
void commit(Plan& plan, const EventTable& table, std::size_t e, const Option& o, double extra_cost);
// "E4+B3 at 1.250 s: ..." warning when the option is not holdable.
void warn_if_impossible(Plan& plan, const Score& score, const EventTable& table, std::size_t e, const Option& o,
                        const HandModel& hand);

}  // namespace gtr::fingering::detail
