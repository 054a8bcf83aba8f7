// Private: the Handrix cost model shared by the window, global and live modes. Tables are built
// once per (fretboard, hand); every query afterwards is a lookup and never allocates.
#pragma once

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <memory>
#include <vector>

#include "gtr/core/guitar.h"
#include "gtr/core/score.h"
#include "gtr/fingering/handrix.h"

namespace gtr::fingering::detail {

inline constexpr int kMaxChord = kStrings;  // at most one note per string
inline constexpr int kFingers = 4;

// Bits set in a 6-bit string mask (no popcount instruction is assumed of the target).
inline int strings_in(unsigned mask6) {
  static constexpr std::int8_t kCount[64] = {0, 1, 1, 2, 1, 2, 2, 3, 1, 2, 2, 3, 2, 3, 3, 4, 1, 2, 2, 3, 2, 3,
                                             3, 4, 2, 3, 3, 4, 3, 4, 4, 5, 1, 2, 2, 3, 2, 3, 3, 4, 2, 3, 3, 4,
                                             3, 4, 4, 5, 2, 3, 3, 4, 3, 4, 4, 5, 3, 4, 4, 5, 4, 5, 5, 6};
  return kCount[mask6 & 63u];
}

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
  // Bit k: note k is a unison copy of an earlier note of the same pitch, played on that note's
  // string and fret (one string, one finger: the two written notes sound once). Not counted in
  // `fretted` nor given a finger of its own.
  std::uint8_t unison_copies = 0;
  // The wrist's flexion the motion gives this chord: 0 when only string 1 is stopped, 1 when only
  // string 6 (the middle of the highest and lowest stopped strings); 0.5 with none stopped.
  float blend = 0.5f;
  std::int8_t top_string = 0;  // the highest string it sounds (1..6)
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
  // The motion keeps the hand where it is through events of open strings only: where it really
  // is (the position of the last event with a stopped note, 0 = none yet) and its wrist blend.
  int fretted_c = 0;
  float fretted_blend = 0.5f;
  double last_onset_s = -1e300;  // onset of the last event played (any): the hand leaves after it
  // Each finger's last press (spot_code, -1 = none yet) and its onset, lifted since or not.
  FingerSpots last_spot{-1, -1, -1, -1};
  std::array<double, kFingers> last_press_s{-1e300, -1e300, -1e300, -1e300};
  FingerSpots spot{-1, -1, -1, -1};
  std::array<double, kStrings + 1> ringing_until_s{};  // per string (1..6): when its note stops
  int top_string = 0;                                  // the last event's highest string, 0 = none yet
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
  // The same cost's parts: finger_cost = (forward ? alpha : beta) * stretch (lambda * |d|^m).
  double stretch(int finger, int c, int string, int fret) const { return stretch_[index(finger - 1, c, string, fret)]; }
  bool forward(int finger, int c, int string, int fret) const {
    return forward_[index(finger - 1, c, string, fret)] != 0;
  }
  // ... plus finger_offset_cost at this offset of the fret from the finger's rest (c + finger - 1), -2..2.
  static int offset(int finger, int c, int fret) { return std::clamp(fret - (c + finger - 1), -2, 2); }
  // Where a note on `string` is played with the hand at c: HandModel::string_band_cost's index, and its price.
  static std::size_t string_band(int string, int c) {
    return static_cast<std::size_t>((string - 1) * kPositionBands + position_band(c));
  }
  double string_band_cost(int string, int c) const { return hand_.string_band_cost[string_band(string, c)]; }
  double stopped_y_mm(int fret) const { return stopped_y_[static_cast<std::size_t>(fret)]; }
  double hand_y_mm(int c) const { return rest_y_[static_cast<std::size_t>(c)]; }
  double position_cost(int c) const { return position_cost_[static_cast<std::size_t>(c)]; }
  // f_wrist: moving the hand from `from` to `to` (0 = not yet placed: free).
  double shift_cost(int from, int to) const {
    if (from <= 0 || from == to) return 0.0;
    return shift_cost_[static_cast<std::size_t>(from) * static_cast<std::size_t>(positions_ + 1) +
                       static_cast<std::size_t>(to)];
  }
  // f_wrist's row from position `from` (> 0), for a search that tests `from != to` itself.
  const double* shift_cost_row(int from) const {
    return &shift_cost_[static_cast<std::size_t>(from) * static_cast<std::size_t>(positions_ + 1)];
  }

  // Every transition_cost is >= 0 (true of the fitted and the hand-set weights; a --param may
  // break it): a search may then stop reading predecessors once their cost alone is too high.
  bool transitions_non_negative() const {
    const HandModel& h = hand_;
    return h.shift_cost_fixed >= 0 && h.shift_cost_per_cm >= 0 &&
           *std::min_element(h.shift_distance_cost.begin(), h.shift_distance_cost.end()) >= 0 &&
           h.quick_shift_cost >= 0 && h.top_string_change_cost >= 0 && h.too_fast_cost >= 0 &&
           h.too_fast_cost_per_s >= 0 && h.cut_sustain_cost >= 0 && h.finger_move_cost >= 0 &&
           h.finger_slide_cost >= 0 && h.finger_cross_cost >= 0;
  }
  // A finger that was down at spot `from` (-1: none) pressing `to` instead.
  double finger_move_cost(std::int16_t from, std::int16_t to) const {
    if (from < 0 || from == to) return 0.0;
    double cost = hand_.finger_move_cost;
    if ((from >> 5) == (to >> 5)) cost += hand_.finger_slide_cost;
    if ((from & 31) == (to & 31)) cost += hand_.finger_cross_cost;
    return cost;
  }
  // ... when it was down (from >= 0) at another spot: the same price from a table, without a branch.
  double moved_finger_cost(std::int16_t from, std::int16_t to) const {
    return move_cost_[static_cast<std::size_t>(((from >> 5) == (to >> 5)) | (((from & 31) == (to & 31)) << 1))];
  }

  // The fastest shift of the hand from position `from` to `to` (s), as the motion makes it.
  double shift_time_s(int from, int to) const {
    return shift_time_s_[static_cast<std::size_t>(from) * static_cast<std::size_t>(positions_ + 1) +
                         static_cast<std::size_t>(to)];
  }
  // What a shift from `from` (wrist blend `from_blend`) to option position `to` (blend `to_blend`)
  // costs for lack of time, when `available_s` lie between the previous onset and this one.
  double too_fast(int from, float from_blend, int to, float to_blend, double available_s) const {
    return too_fast_price(shift_lacking_s(from, from_blend, to, to_blend, available_s));
  }
  // ... the time it lacks (<= 0: none).
  double shift_lacking_s(int from, float from_blend, int to, float to_blend, double available_s) const {
    if (from <= 0 || from == to) return 0.0;
    return shift_lacking_s(true, from, from_blend, to, to_blend, available_s);
  }
  // ... when `shifts` (from > 0, from != to); else a price never charged.
  double shift_lacking_s(bool shifts, int from, float from_blend, int to, float to_blend, double available_s) const {
    return shift_need_s(shifts, from, from_blend, to, to_blend) - (available_s - hand_.shift_lost_s);
  }
  // ... the time the shift needs (the same proviso).
  double shift_need_s(bool shifts, int from, float from_blend, int to, float to_blend) const {
    return std::max(shifts ? shift_time_s(from, to) : 0.0,
                    hand_.wrist_turn_s * std::abs(static_cast<double>(to_blend - from_blend)));
  }
  double too_fast_price(double lacking_s) const {
    return lacking_s > 0.0 ? hand_.too_fast_cost + hand_.too_fast_cost_per_s * lacking_s : 0.0;
  }

  // What finger i pressing spot `to` at `onset_s` costs for lack of time since its last press.
  double finger_too_fast(const HandState& h, int i, std::int16_t to, double onset_s) const {
    const auto is = static_cast<std::size_t>(i);
    return finger_too_fast(h.last_spot[is], to, onset_s - h.last_press_s[is]);
  }
  // ... a finger pressing `to` `gap` seconds after it pressed `from` (-1: none).
  // Worked out without branches (the searches price many fingers whose moves and gaps vary at
  // random): the time finger_lacking_s gives, but <= 0 rather than 0 after a long gap (the travel
  // is at most finger_travel_max_s_), which prices the same.
  double finger_too_fast(std::int16_t from, std::int16_t to, double gap) const {
    const bool moves = (from >= 0) & (from != to);
    const std::size_t at = moves ? static_cast<std::size_t>(from) * kSpotCodes + static_cast<std::size_t>(to) : 0;
    const double lacking = hand_.finger_reuse_s + finger_travel_s_[at] - gap;
    const double price = hand_.too_fast_cost + hand_.too_fast_cost_per_s * lacking;
    return moves & (lacking > 0.0) ? price : 0.0;
  }
  // ... the time it lacks (<= 0: none).
  double finger_lacking_s(std::int16_t from, std::int16_t to, double gap) const {
    if (from < 0 || from == to) return 0.0;
    if (gap >= hand_.finger_reuse_s + finger_travel_max_s_) return 0.0;
    return hand_.finger_reuse_s +
           finger_travel_s_[static_cast<std::size_t>(from) * kSpotCodes + static_cast<std::size_t>(to)] - gap;
  }

  // HandModel::top_string_change_cost times the strings the highest one moves (from a table).
  double top_string_change_cost(int from_top, int to_top) const {
    return top_change_cost_[static_cast<std::size_t>(from_top - to_top + kStrings)];
  }
  // HandModel::cut_sustain_cost times the strings (bit s - 1) a new note cuts (from a table).
  double cut_sustain_cost(unsigned strings) const { return cut_cost_[strings & 63u]; }
  // The learned phrase terms between events: a shift from `from_c` into option `o` sooner than
  // quick_shift_gap_s after the last event, and the highest string moving from `from_top`.
  double phrase_cost(int from_c, int from_top, int to_c, int to_top, double gap_s) const {
    double cost = 0.0;
    if (from_c > 0 && from_c != to_c && gap_s < hand_.quick_shift_gap_s) cost += hand_.quick_shift_cost;
    if (from_top > 0) cost += top_string_change_cost(from_top, to_top);
    return cost;
  }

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
  // What a voicing costs beyond its fingers wherever the hand is: L when no hand holds it, and
  // HandModel::unison_cost for each unison copy it plays once.
  // Also the learned string_cost of each note and span_cost_per_fret of its stretch.
  double voicing_extra(const Voicing& v) const {
    double cost = (v.holdable ? 0.0 : hand_.large_cost) + hand_.unison_cost * strings_in(v.unison_copies);
    for (int k = 0; k < v.n; ++k)
      if (!(v.unison_copies & (1u << k)))
        cost += hand_.string_cost[static_cast<std::size_t>(v.string[static_cast<std::size_t>(k)] - 1)];
    if (v.fretted >= 2) cost += hand_.span_cost_per_fret * (v.fmax - v.fmin);
    return cost;
  }
  // What an open string costs with the hand at c.
  double open_cost(int c) const { return hand_.open_cost + (c >= 5 ? hand_.open_in_position_cost : 0.0); }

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
  std::vector<double> stretch_;        // ... lambda * |d|^m
  std::vector<std::uint8_t> forward_;  // ... d_y >= 0
  std::vector<double> stopped_y_;      // [fret] y of the press point (mm from the nut)
  std::vector<double> rest_y_;         // [c] y of the index finger's rest point
  std::vector<double> position_cost_;  // [c]
  std::vector<double> shift_time_s_;   // [from * (C + 1) + to]
  std::vector<double> press_x_;        // [spot_code] x of the press point (mm)
  static constexpr std::size_t kSpotCodes = (kStrings << 5) + 32;
  std::vector<double> finger_travel_s_;  // [from * kSpotCodes + to] a fingertip's travel between spots (s)
  std::vector<double> shift_cost_;       // [from * (C + 1) + to] f_wrist
  static constexpr double finger_travel_max_s_ = 0.30;
  // moved_finger_cost by [same string | same fret << 1]: HandModel::finger_move_cost plus
  // finger_slide_cost and finger_cross_cost, as they apply, summed in finger_move_cost's order.
  std::array<double, 4> move_cost_{};
  std::array<double, 2 * kStrings + 1> top_change_cost_{};  // [from - to + kStrings]
  std::array<double, 64> cut_cost_{};                       // [string mask]
};

// One way to play an event: a voicing at a hand position, its fingers and costs.
struct Option {
  Voicing v;
  Fingered fing;
  int c = 1;
  double cost = 0.0;                 // static: resolveFingers + position; + L if not holdable
  FingerSpots spot{-1, -1, -1, -1};  // fingers down after this event
};

// What transition_cost reads of an option, packed in 16 bytes: the searches' hot loop reads these,
// not the 100-byte Option.
struct TransitionView {
  std::uint64_t spots = 0;  // Option::spot, finger i + 1's code in bits 16 i .. 16 i + 15
  float blend = 0.5f;       // Voicing::blend
  std::int16_t c = 1;
  std::int8_t top_string = 0;
  std::uint8_t string_mask = 0;
  std::int16_t spot(std::size_t i) const { return static_cast<std::int16_t>(spots >> (16 * i)); }
};
inline TransitionView view_of(const Option& o) {
  TransitionView t;
  for (std::size_t i = 0; i < kFingers; ++i)
    t.spots |= std::uint64_t{static_cast<std::uint16_t>(o.spot[i])} << (16 * i);
  t.blend = o.v.blend;
  t.c = static_cast<std::int16_t>(o.c);
  t.top_string = o.v.top_string;
  t.string_mask = o.v.string_mask;
  return t;
}

struct EventTable;

// The phrase-reach prices of EventTable::reach_cost an event at a time, from the notes of the
// events up to kReachEvents.back() either side: running per-key counts over a short ring of
// events, and a ring of priced rows. A search reading the events in order (with its look-ahead)
// keeps memory flat in the piece's length; any order gives the same prices (out of order costs a
// recount). Refers to the score and the model it was made with (both outlive the table).
class PhraseReach {
 public:
  PhraseReach(const Score& score, const CostModel& model, int positions);
  // The notes of the events within kReachEvents[k] of e (not e's own): how many (`around`, false
  // when none), and of those how many each reach key reaches (`reached`, reach_keys of them).
  bool scale(const EventTable& t, std::size_t e, int k, double& around, const std::int32_t*& reached);
  // reach_cost of the reach keys at event e (reach_keys doubles, valid until the next call): those
  // of the event's options (EventTable::proto_reach_keys), every key when the table has none.
  const double* prices(const EventTable& t, std::size_t e);

 private:
  void cover(const EventTable& t, std::size_t a, std::size_t b);  // running sums for events a..b
  // Per reach key, 1 if a note of `pitch` is within its reach (a row of reach_keys), nullptr when no
  // string plays the pitch; a MIDI pitch's row is worked out once.
  const char* keys_reaching(int pitch, int C);
  std::uint32_t* sums(std::size_t j) { return &sums_[(j % kSums) * (row_ + 1)]; }

  static constexpr std::size_t kSums = 64;   // > 2 * kReachEvents.back() + 2
  static constexpr std::size_t kRows = 128;  // priced rows kept: more than any look-ahead reads back
  const Score* score_;
  const CostModel* model_;
  std::size_t row_;
  // Per event j in [lo_, hi_]: the notes of the events from a restart point up to j within reach
  // of each key, and (at [row_]) all such notes: differences give any stretch's counts.
  std::vector<std::uint32_t> sums_;
  std::size_t lo_ = 0, hi_ = 0;
  bool any_ = false;
  std::vector<double> rows_;
  std::vector<std::size_t> row_event_;
  std::vector<std::int32_t> reached_;
  std::vector<char> at_;  // keys_reaching's row for a pitch outside MIDI's
  static constexpr int kPitches = 128;
  std::vector<char> reaching_;              // [pitch * row_ + key]
  std::vector<std::int8_t> pitch_reached_;  // per pitch: -1 not yet worked out, 0 no string plays it, 1 a row
};

// The events of a score with every option of each. Built once per plan.
struct EventTable {
  std::vector<std::vector<std::size_t>> events;  // note indices per event (score order)
  std::vector<double> onset_s;                   // per event
  // Events with the same pitches (in order) share their options: protos[proto[e]], sorted by
  // hand position c; proto_c_start[proto * (C + 2) + c] is the first with position >= c.
  std::vector<std::vector<Option>> protos;
  std::vector<std::uint32_t> proto;
  std::vector<std::uint32_t> proto_c_start;
  std::vector<std::uint8_t> ringing_notes;  // per event, bit k: its k-th note still sounds at the next event
  // The phrase around each event, seen from where an option plays it (reach_key): per scale
  // (kReachEvents), the share of the notes of the events within that many on
  // either side (not the event's own) that neither an open string nor a stop within reach plays,
  // [(e * reach_keys + key) * kReachScales + k] (built for the fit only); and what that costs (HandModel::
  // phrase_reach_cost), [e * reach_keys + key]. Within reach: of a stopped voicing, 3 frets
  // either side of its middle fret; of open strings, the hand's four frets from c and one more
  // either side. The searches' tables price a few events at a time instead (lazy_reach, flat in
  // the piece's length); reach_price is filled whole only for the fit.
  std::vector<float> unreached;
  std::vector<double> reach_price;
  std::shared_ptr<PhraseReach> lazy_reach;
  // Per proto with lazy_reach, bit key: some option has that reach_key (all lazy_reach prices; the
  // others are never read). Empty when the keys do not fit one word.
  std::vector<std::uint64_t> proto_reach_keys;
  static int reach_keys(int positions) { return 2 * (positions + 1); }
  int reach_key(const Option& o) const {
    if (o.v.fretted == 0) return o.c;
    return positions + 1 + std::clamp((o.v.fmin + o.v.fmax + 1) / 2, 1, positions);
  }
  double reach_cost(std::size_t e, const Option& o) const { return reach_cost_from(reach_costs(e), o); }
  // ... from event e's row of prices, per reach key (nullptr: none priced), for a search pricing
  // many options of one event.
  const double* reach_costs(std::size_t e) const {
    if (lazy_reach) return lazy_reach->prices(*this, e);
    return reach_price.empty() ? nullptr : &reach_price[e * static_cast<std::size_t>(reach_keys(positions))];
  }
  double reach_cost_from(const double* prices, const Option& o) const {
    return prices ? prices[static_cast<std::size_t>(reach_key(o))] : 0.0;
  }
  const std::vector<Option>& options(std::size_t e) const { return protos[proto[e]]; }
  std::vector<std::vector<TransitionView>> proto_views;  // per proto, view_of each option
  const TransitionView* views(std::size_t e) const { return proto_views[proto[e]].data(); }
  std::uint32_t c_begin(std::size_t e, int c) const {
    return proto_c_start[static_cast<std::size_t>(proto[e]) * static_cast<std::size_t>(positions + 2) +
                         static_cast<std::size_t>(c)];
  }
  // Strings (bit s-1) whose note, played as `o` at event e, still sounds at the next event.
  unsigned rings_mask(std::size_t e, const Option& o) const {
    unsigned rings = 0;
    const unsigned notes = ringing_notes[e];
    for (int k = 0; k < o.v.n; ++k)
      if (notes & (1u << k)) rings |= 1u << (o.v.string[static_cast<std::size_t>(k)] - 1);
    return rings;
  }
  int positions = 0;  // C
};

// `avoid`: rehearsal feedback; an event with an avoided note gets its own copy of the options, the
// avoided ones priced HandModel::avoid_cost more. `phrase_features`: fill EventTable::unreached
// and reach_price whole (the fit's features); else the prices come a few events at a time
// (EventTable::lazy_reach, referring to `score` and `model`).
EventTable build_event_table(const Score& score, const CostModel& model, double chord_tolerance_s,
                             const std::vector<AvoidedFingering>& avoid = {}, bool phrase_features = false);

// A new note cuts a sounding one only when that one still had this long to ring.
inline constexpr double kCutToleranceS = 0.03;

// Strings (bit s-1) whose note in hand state `h` would still ring at `onset_s`.
inline unsigned ringing_mask(const HandState& h, double onset_s) {
  unsigned m = 0;
  for (int s = 1; s <= kStrings; ++s)
    if (h.ringing_until_s[static_cast<std::size_t>(s)] > onset_s + kCutToleranceS) m |= 1u << (s - 1);
  return m;
}

// Context cost of playing option `o` from hand state `h` (whose ringing strings at the option's
// onset are `ringing`, from ringing_mask): f_wrist (shift), a shift that cannot be made in the time
// since the previous event, fingers that must move, and notes still sounding that a new note on
// their string would cut. Inline: the hot loop of every mode.
inline double context_cost(const CostModel& model, const HandState& h, unsigned ringing, const Option& o,
                           double onset_s) {
  double cost =
      model.shift_cost(h.c, o.c) + model.phrase_cost(h.c, h.top_string, o.c, o.v.top_string, onset_s - h.last_onset_s);
  if (o.v.fretted > 0) cost += model.too_fast(h.fretted_c, h.fretted_blend, o.c, o.v.blend, onset_s - h.last_onset_s);
  if (ringing & o.v.string_mask) cost += model.cut_sustain_cost(ringing & o.v.string_mask);
  for (int i = 0; i < kFingers; ++i) {
    const auto is = static_cast<std::size_t>(i);
    if (o.spot[is] < 0) continue;
    cost += model.finger_move_cost(h.spot[is], o.spot[is]);
    cost += model.finger_too_fast(h, i, o.spot[is], onset_s);
  }
  return cost;
}
inline double context_cost(const CostModel& model, const HandState& h, const Option& o, double onset_s) {
  return context_cost(model, h, ringing_mask(h, onset_s), o, onset_s);
}

// The hand after playing `o` (notes of the event `notes`, for their durations).
inline void advance(HandState& h, const Option& o, const Score& score, const std::vector<std::size_t>& notes) {
  h.c = o.c;
  h.top_string = o.v.top_string;
  if (o.v.fretted > 0) h.fretted_c = o.c, h.fretted_blend = o.v.blend;
  if (!notes.empty()) h.last_onset_s = score.notes[notes.front()].onset_s;
  for (int k = 0; k < o.v.n; ++k) {
    const auto ks = static_cast<std::size_t>(k);
    const int s = o.v.string[ks];
    const Note& n = score.notes[notes[ks]];
    double& until = h.ringing_until_s[static_cast<std::size_t>(s)];
    // A unison copy sounds with its first note: the string rings as long as the longer of them.
    until = (o.v.unison_copies & (1u << k)) ? std::max(until, n.onset_s + n.duration_s) : n.onset_s + n.duration_s;
    // A finger left on this string at another fret has had to lift.
    for (int i = 0; i < kFingers; ++i) {
      const auto is = static_cast<std::size_t>(i);
      if (h.spot[is] >= 0 && (h.spot[is] >> 5) == s && h.spot[is] != o.spot[is]) h.spot[is] = -1;
    }
  }
  for (int i = 0; i < kFingers; ++i) {
    const auto is = static_cast<std::size_t>(i);
    if (o.spot[is] < 0) continue;
    h.spot[is] = o.spot[is];
    h.last_spot[is] = o.spot[is];
    h.last_press_s[is] = h.last_onset_s;
  }
}

// CostModel::shift_cost from `a` to `b`, as transition_cost computes it (a search that prunes by it
// first then shares it with transition_cost: the compiler sees one expression).
[[gnu::always_inline]] inline double shift_cost(const CostModel& model, const TransitionView& a,
                                                const TransitionView& b) {
  return a.c > 0 && a.c != b.c ? model.shift_cost_row(a.c)[b.c] : 0.0;
}

// What transition_cost reads of the time between two events (gap_s: the later onset - the earlier),
// worked out once per pair of events rather than once per pair of options.
struct EventGap {
  double s;
  double quick_shift_cost;  // phrase_cost's price of a shift in this gap: 0 unless it is quick
  double available_s;       // what shift_lacking_s subtracts from a shift's need
};
inline EventGap event_gap(const CostModel& model, double gap_s) {
  const HandModel& hm = model.hand();
  return {gap_s, gap_s < hm.quick_shift_gap_s ? 0.0 + hm.quick_shift_cost : 0.0, gap_s - hm.shift_lost_s};
}

// What playing option `b` right after option `a` costs (a_rings: the strings `a` leaves sounding,
// EventTable::rings_mask; gap: event_gap of b's onset - a's): the context costs of the window mode with the
// hand state that `a` leaves behind. The state is one option, so a shift's time is checked at every
// change of position, also into an event of open strings (the motion would make it later, before
// the next stopped note): stricter than the motion needs, never looser. The global mode's edge.
[[gnu::always_inline]] inline double transition_cost(const CostModel& model, const TransitionView& a, unsigned a_rings,
                                                     const TransitionView& b, const EventGap& gap) {
  const HandModel& hm = model.hand();
  // shift_cost + phrase_cost + too_fast, summed as they would be, with the shift tested once and
  // the prices chosen rather than branched to (in the searches' hot loop which options shift, and
  // which shifts are too fast, is a coin toss to the branch predictor).
  const bool shifts = a.c > 0 && a.c != b.c;
  const double shift = shift_cost(model, a, b);
  double phrase = shifts ? gap.quick_shift_cost : 0.0;
  if (a.top_string > 0) phrase += model.top_string_change_cost(a.top_string, b.top_string);
  double cost = shift + phrase;
  const double lacking = model.shift_need_s(shifts, a.c, a.blend, b.c, b.blend) - gap.available_s;
  const double price = hm.too_fast_cost + hm.too_fast_cost_per_s * lacking;
  cost += shifts && lacking > 0.0 ? price : 0.0;
  cost += model.cut_sustain_cost(a_rings & b.string_mask);
  // The fingers down in both that move, found without a branch per finger: per 16-bit lane i
  // (finger i + 1), its top bit set when the finger moves.
  constexpr std::uint64_t kTop = 0x8000800080008000u, kLow = ~kTop;
  const std::uint64_t differ = a.spots ^ b.spots;
  std::uint64_t moved =
      ~(a.spots | b.spots) & (((differ & kLow) + kLow) | differ) & kTop;  // both down (>= 0), not equal
  for (; moved; moved &= moved - 1) {
    const auto i = static_cast<std::size_t>(std::countr_zero(moved) / 16);
    cost += model.moved_finger_cost(a.spot(i), b.spot(i)) + model.finger_too_fast(a.spot(i), b.spot(i), gap.s);
  }
  return cost;
}
inline double transition_cost(const CostModel& model, const Option& a, unsigned a_rings, const Option& b,
                              double gap_s) {
  return transition_cost(model, view_of(a), a_rings, view_of(b), event_gap(model, gap_s));
}

// Why no hand plays a voicing as it stands (large_cost): a string doubled, a span too wide, or
// more stopped notes than fingers.
inline Unplayable unplayable_reason(const Voicing& v) {
  return v.doubled ? Unplayable::kStrings : !v.holdable ? Unplayable::kSpan : Unplayable::kFingers;
}

// Writes the option chosen for event e into the plan (string, fret, finger, position, barre, cost).
void commit(Plan& plan, const EventTable& table, std::size_t e, const Option& o, double extra_cost);
// "E4+B3 at 1.250 s: ..." warning when the option is not holdable.
void warn_if_impossible(Plan& plan, const Score& score, const EventTable& table, std::size_t e, const Option& o,
                        const HandModel& hand);

}  // namespace gtr::fingering::detail
