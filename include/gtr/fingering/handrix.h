// The Handrix fingering optimiser (ElKoura & Singh 2003, as the design paper describes it), with an
// exact global mode and an incremental live mode beside the windowed one.
//
// The model. The hand sits at position c: the fret under the index finger; finger i rests behind
// fret c + i - 1 (one finger per fret). Pressing string s at fret f with finger i costs
//     f_i(c) = lambda_i * alpha_i * |d|^m_i   if d_y >= 0   (target toward the body)
//              lambda_i * beta_i  * |d|^m_i   if d_y <  0,
// with d = target - rest point of finger i in the fretboard frame, in centimetres from the real
// fret geometry (Fretboard::press_point), not in fret numbers. resolveFingers(c, t) goes through
// the sounding strings of event t from high to low, each fretted one taking the cheapest unused
// finger (g_i = L for a finger already used in the chord); open strings need no finger; a barre
// (the index across the strings of the chord's lowest fret) is tried as well with its own cost.
// Chords whose fretted notes span more than the hand can stretch (from `hand_size_mm`) are never
// chosen while another way exists; a chord with no playable way gets the least bad one and a
// warning naming its notes and time.
//
// Window mode (Handrix's sliding window): event T is decided reading W events ahead and committed,
// then the window slides. Handrix minimised chi(c) = f_wrist(c) + sum_{t=T}^{T+W-1}
// resolveFingers(c, t), the hand held at one c across the window; here T takes the option on the
// cheapest path, under the same costs as the global mode (shifts, fingers moving, cut sustains
// between events), through T .. T+W-1 that continues the choice made at T-1. On ClassTab that
// agrees with the players about as well as the global mode (the held-c sum did half a point worse)
// and it still needs only W events ahead. Global mode: the exact minimum of the same costs over the
// whole piece by dynamic programming over (hand position x fingering) states. Live mode: each note
// is decided when it arrives, from the past only.
//
// Plain functions over plain data; any thread. LiveFingerer is one object per stream, not shared.
#pragma once

#include <algorithm>
#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "gtr/core/hand_limits.h"
#include "gtr/fingering/finger_pass.h"
#include "gtr/fingering/fitted_model.h"
#include "gtr/fingering/plan.h"

namespace gtr::fingering {

// Parameters of one fretting finger in the cost above.
struct FingerParams {
  double alpha = 1.0;   // weight when the finger reaches toward the body (d_y >= 0)
  double beta = 1.0;    // weight when it reaches toward the nut (d_y < 0)
  double lambda = 1.0;  // preference between fingers: lower = preferred
  double m = 2.0;       // how fast the cost grows with the stretch
  double use = 0.0;     // pressing a note with this finger at all (learned: the players' habits)
};

// Bands of hand positions for HandModel::position_band_cost: 1, 2-3, 4-5, 6-7, 8-9, 10-12, 13 up.
inline constexpr int kPositionBands = 7;
inline int position_band(int c) { return c <= 1 ? 0 : c >= 13 ? 6 : c >= 10 ? 5 : c / 2; }

// The phrase around an event, for HandModel::phrase_reach_cost: this many events on either side.
inline constexpr int kReachScales = 4;
inline constexpr std::array<std::size_t, kReachScales> kReachEvents{2, 4, 8, 16};

// Bands of a shift's length in frets for HandModel::shift_distance_cost: 1, 2, 3-4, 5-7, 8 up.
inline constexpr int kShiftBands = 5;
inline int shift_band(int frets) { return frets <= 2 ? std::max(frets, 1) - 1 : frets <= 4 ? 2 : frets <= 7 ? 3 : 4; }

enum class Skill { kNovice, kIntermediate, kExpert };
Skill parse_skill(std::string_view text);  // "novice" | "intermediate" | "expert"; InputError otherwise
const char* to_string(Skill skill);

struct HandModel {
  // Index (0) .. little (3). The weights fitted to human tabs (gtr/fingering/fit.h) are the
  // defaults: fitted_model.h. The hand-set ones (set_hand_set_weights) meet alpha1 < beta1,
  // alpha2 < beta2, alpha3 > beta3, alpha4 > beta4 (index and middle reach forward more easily, ring
  // and little backward); the tabs' players reach forward with the index more than that.
  std::array<FingerParams, 4> finger{{{fitted::finger1_alpha, fitted::finger1_beta, 1.00, 2.0, fitted::finger1_use},
                                      {fitted::finger2_alpha, fitted::finger2_beta, 1.05, 2.0, fitted::finger2_use},
                                      {fitted::finger3_alpha, fitted::finger3_beta, 1.10, 2.0, fitted::finger3_use},
                                      {fitted::finger4_alpha, fitted::finger4_beta, 1.25, 2.0, fitted::finger4_use}}};
  double hand_size_mm = 190.0;             // hand length, wrist crease to middle fingertip (adult mean ~190)
  double span_fraction = 0.62;             // widest index-to-little stretch along the neck / hand length
  double press_cost = fitted::press_cost;  // stopping a string at all (an open string costs nothing)
  double barre_cost = fitted::barre_cost;  // laying the index flat across strings
  double barre_per_string = fitted::barre_per_string;  // ... and for each string it covers
  double height_cost_per_cm =
      fitted::height_cost_per_cm;  // the hand sitting up the neck, per cm of the index from the nut
  double open_in_position_cost =
      fitted::open_in_position_cost;  // an open string while the hand is at fret >= 5 (timbre, legato)
  double shift_cost_per_cm = fitted::shift_cost_per_cm;  // f_wrist: moving the hand along the neck, per cm
  double shift_cost_fixed = fitted::shift_cost_fixed;    // f_wrist: any shift at all (the hand lifts and lands)
  std::array<double, kShiftBands> shift_distance_cost =
      fitted::shift_distance_cost;  // ... learned, by shift_band of its length
  // The treble strings lie nearest the palm, so the fingers curl more to stop them and their
  // spread along the neck narrows: a first-position G or D on strings 1-2 falls to the little
  // finger, the same fret on the bass strings to the ring finger (as in the tabs). How far the
  // little finger's rest point moves toward the nut on string 1, in frets (the ring finger 2/3 of
  // it, the middle 1/3; nothing on the middle and bass strings).
  double finger_curl_frets = 1.0;
  double finger_move_cost = fitted::finger_move_cost;    // a finger that was down elsewhere moves to a new spot
  double finger_slide_cost = fitted::finger_slide_cost;  // ... along its string (a guide finger)
  double finger_cross_cost = fitted::finger_cross_cost;  // ... to another string at the same fret
  // Time: a shift along the neck takes the fastest minimum-jerk move the hands can make (`limits`,
  // the HandLimits the motion holds too: peak speed 1.875 D/T, peak acceleration 5.774 D/T^2, never
  // under min_shift_s; a change of the wrist's flexion between the bass-only and the treble-only
  // hand, 25 deg at 70 % of 700 deg/s, takes wrist_turn_s at the most). The hand leaves
  // shift_lost_s' worth after the previous event's onset and must be down before the next
  // (plucked 20 ms after the previous onset, pressed 10 ms before). A shift that cannot fit in the
  // time between the events costs too_fast_cost plus too_fast_cost_per_s for every second it lacks.
  // The price is about two shifts, not a ban: at 10 + 100/s the window mode played 88.5 % of the
  // ClassTab MIDI notes (ik_perform_sweep) but agreed with the human tabs 1.6 points less (held-out
  // strings 86.05 %), as the players' own shifts are often quicker than the motion's; at 1 + 20/s
  // it plays 88.0 % (87.2 % with no time cost) and agrees as well as before (87.85 %).
  HandLimits limits;  // (the shift's: hand_speed_mm_s, hand_accel_mm_s2, min_shift_s)
  double wrist_turn_s = 0.0957;
  double shift_lost_s = 0.030;
  double too_fast_cost = fitted::too_fast_cost;
  double too_fast_cost_per_s = fitted::too_fast_cost_per_s;
  // ... and once the hands were seen to fail for lack of time (rehearsal, perform::rehearse: a
  // miss the motion calls too fast), the re-plans price it as the hands need it: the players of
  // the tabs shift quicker than the motion does, these hands do not. ClassTab MIDI misses without
  // avrv356p (ik_perform_sweep --rehearse 3): 580 at the plan's 1 + 20/s, 524 at 10 + 100/s, 533
  // at 4 + 200/s, 557 at 20 + 300/s. Since open strings no longer hold the fretting hand (ik::Motion):
  // 470 at 1 + 20/s, 460 at 5 + 50/s, 445 at 10 + 100/s, 458 at 4 + 200/s, 473 at 10 + 200/s, 479
  // at 20 + 300/s. The first plan (and `guitarist eval`) is unchanged.
  double rehearsal_too_fast_cost = 10.0;
  double rehearsal_too_fast_cost_per_s = 100.0;
  // The same finger pressing a new spot: it holds its last note at least finger_reuse_s past that
  // onset (pressed 10 ms before, held 5 ms after, lifted in 12 ms at the quickest, pressed again
  // in 30 ms), then travels between the spots no faster than a fingertip moves (minimum jerk at
  // finger_speed_mm_s, never under finger_travel_min_s). Short of that time it is too fast, priced
  // like a shift. (A repeated note on the same spot is not counted: a player keeps the finger down.)
  // These are the optimiser's own allowance, not limits.finger_speed_mm_s (1000 mm/s, the posed
  // hands'): set at 1500 before the limits had one home, and left so (a refactor changes no plan).
  double finger_reuse_s = 0.057;
  double finger_speed_mm_s = 1500.0;
  double finger_travel_min_s = 0.05;
  // The index may stop a note this many frets behind the hand position (reaching back): the
  // positions tried for a voicing run from the one whose little finger reaches its highest fret to
  // this many frets above its lowest.
  double index_reach_back_frets = 1.0;
  // A unison (the same pitch twice in one chord) played once, on one string: one written note does
  // not sound on its own. Dearer than a two-string unison the hand holds easily, far cheaper than
  // one it cannot (L), so an arrangement's doubled voices no longer force impossible stretches.
  // ClassTab MIDI misses without avrv356p (ik_perform_sweep --rehearse 3 --param unison_cost=X):
  // 672 with no such way, 599 at 3, 579 at 8 (both losing two-string unisons the hand held), 580
  // at 20 with no file worse.
  double unison_cost = fitted::unison_cost;
  double cut_sustain_cost = fitted::cut_sustain_cost;  // a still-sounding note cut short by a new note on its string
  // Terms learned from the human tabs (gtr/fingering/fit.h) beside the hand's own; 0 leaves one out.
  double open_cost = fitted::open_cost;  // any open string (open_in_position_cost adds to it)
  std::array<double, kStrings> string_cost =
      fitted::string_cost;  // a note on string s (index s - 1): the bass low, the melody high
  std::array<double, kPositionBands> position_band_cost = fitted::position_band_cost;  // the hand in position_band(c)
  // Where each string is played: a note on string s with the hand in band b, [(s - 1) * kPositionBands + b].
  std::array<double, kStrings* kPositionBands> string_band_cost = fitted::string_band_cost;
  // Finger i pressing fret f with the hand at c: f - (c + i - 1) frets off its rest, clamped to -2..2,
  // [(i - 1) * 5 + offset + 2] (index reaching back, little finger stretching: the players' habits).
  std::array<double, 4 * 5> finger_offset_cost = fitted::finger_offset_cost;
  double span_cost_per_fret = fitted::span_cost_per_fret;  // a chord's stopped notes spread over frets (fmax - fmin)
  double quick_shift_cost = fitted::quick_shift_cost;  // a shift into an event under quick_shift_gap_s after the last
  double quick_shift_gap_s = 0.25;                     //   (players shift at rests and long notes)
  double top_string_change_cost =
      fitted::top_string_change_cost;  // per string the event's highest string moves (a melody kept on one string)
  // The hand where the phrase around it does not fit: per kReachEvents scale, times the share of
  // its notes neither an open string nor a stop within reach plays (a position held across a
  // phrase; detail::EventTable::unreached says what is within reach).
  std::array<double, kReachScales> phrase_reach_cost = fitted::phrase_reach_cost;
  // Rehearsal (HandrixOptions::avoid): what a way of playing a note costs more once the hands were
  // seen to fail with it: more than most alternatives' extra cost, so another way is tried, yet a
  // price, not a ban. ClassTab MIDI misses without avrv356p after 4 rounds (ik_perform_sweep
  // --rehearse 4 --param avoid_cost=X): 885 at 1, 778 at 2, 705 at 4, 681 at 8, 688 at 16 and 50.
  // Since unisons played once and the rehearsal's time price (--rehearse 3): 533 at 5, 504 at 8,
  // 493 at 12, 490 at 16, 498 at 24.
  double avoid_cost = 16.0;
  double large_cost = 1e6;  // L: an impossible assignment
  // Options of an event costing more than its best by this much are dropped before the search
  // (bigger than any context cost can be: a shift across the neck plus six cut notes).
  double prune_margin = 30.0;

  double span_mm() const { return hand_size_mm * span_fraction; }
};

// A way of playing score note `note` (its index) that the posed hands were seen to fail with:
// string, fret and left finger (0 = open). See perform::rehearse.
struct AvoidedFingering {
  std::size_t note = 0;
  int string = 1, fret = 0, finger = 0;
};

struct HandrixOptions {
  HandModel hand;
  // Rehearsal feedback: window and global modes price every option that plays one of these notes
  // the avoided way HandModel::avoid_cost more (the live mode decides before any rehearsal).
  std::vector<AvoidedFingering> avoid;
  int lookahead = 6;  // W: note events read ahead (window mode)
  // Window mode: each event's options extend only the previous event's this many cheapest ways
  // to get there (a beam; the global mode and the rehearsal's re-plans read them all). 4 keeps
  // the ClassTab figures of reading them all at half the time.
  int window_beam = 4;
  double chord_tolerance_s = 0.025;  // notes whose onsets lie this close form one event
  // Live mode: each chord note re-solves the chord so far as one event (all its voicings and hand
  // positions), which may move the chord's earlier notes (LiveFingerer::chord_note). Off, each
  // note is placed around the ones already announced and never moves them. plan_live turns it on;
  // a caller that cannot revise what it already sent leaves it off.
  bool live_revise_chord = false;
  // Live mode as the live hands play it (perform::LivePerformer; with live_revise_chord): a chord
  // is voiced as a guitarist voices what the keys ask. A unison copy (a pitch already in the
  // chord) is played once, on its first note's string (LiveFingerer::chord_lead). A new note no
  // hand can hold with the chord's notes already sounded (span, a string, a finger) is left out:
  // fret -1, NoteFingering::unplayable says why, the chord as it was. A sounded note whose hand
  // could not press it in time (reach) sounded wrong anyway: it no longer holds the hand where it
  // was asked, the rest of the chord is placed where the hand reaches. Up to kMaxChordKeys keys.
  bool live_as_played = false;
  // Window and global modes: the fingers chosen again over the planned strings and frets, a held
  // hand shape at a time (gtr/fingering/finger_pass.h).
  FingerPassOptions finger_pass;

  // Presets: novice prefers the open position, reads little ahead, stretches little; expert reads
  // far ahead, shifts cheaply and is at home high on the neck. `hand_size_mm` overrides the preset's.
  static HandrixOptions preset(Skill skill, std::optional<double> hand_size_mm = std::nullopt);
};

// Sets one model parameter by its field name ("shift_cost_fixed", "lookahead", "finger2.alpha",
// ...), for experiments (`guitarist eval --param name=value`). InputError for an unknown name.
void set_parameter(HandrixOptions& options, std::string_view name, double value);

// Handrix's sliding window, W = lookahead events (method "window").
Plan plan_window(const Score& score, const Fretboard& board, const HandrixOptions& options = {});
// The exact optimum of the same costs over the whole piece (method "global").
Plan plan_global(const Score& score, const Fretboard& board, const HandrixOptions& options = {});
// Every note decided on arrival by a LiveFingerer, in onset order (method "live").
Plan plan_live(const Score& score, const Fretboard& board, const HandrixOptions& options = {});

// The hands' fingers for a plan whose strings and frets are given (a tab's): the left hand's by the
// finger pass (when options.finger_pass.enabled) around the fingers the score's notes give, which
// stay, the right hand's by assign_right_hand. Strings and frets stay.
void finger_given(const Score& score, const Fretboard& board, Plan& plan, const HandrixOptions& options = {});

// The plucking hand: thumb (p) for strings 4-6, i m a on the treble with alternation (no finger
// plucks twice in a row where another can), chords one finger per string. Fills Plan::notes[].pluck.
void assign_right_hand(const Score& score, Plan& plan, double chord_tolerance_s = 0.025);

// Incremental fingering for live input: every note is decided when it arrives, from what came
// before only. Notes whose onsets lie within the chord tolerance of the current event's first note
// join it as a chord (strings and fingers already used stay taken). No allocation after
// construction; one thread at a time (the live-input thread), not real-time-callback code only
// because it is not needed there.
// What the live hands can do at a note-on, for LiveFingerer::on_note (perform::LiveHands fills it
// from where the hand really is and how fast it moves; the fingering prices it). Plain data.
struct LiveReach {
  static constexpr int kPositions = 32;  // hand positions 0..31 (0 unused)
  // Per hand position c: seconds after the note-on before a finger of a hand at or heading for c
  // can press (0: at once, the fingers are over it). Beyond kPositions: the last entry.
  std::array<double, kPositions> press_delay_s{};
  double max_delay_s = 0.050;  // a note whose finger presses later than this sounds wrong
  int hand_position = 0;       // where the hand is or is heading (0: not placed yet: every c at once)
  double delay(int c) const { return press_delay_s[static_cast<std::size_t>(c < kPositions ? c : kPositions - 1)]; }
};

class LiveFingerer {
 public:
  // Keys one chord takes with HandrixOptions::live_as_played (unison copies and notes left out
  // among them); otherwise one per string.
  static constexpr int kMaxChordKeys = 2 * kStrings;
  explicit LiveFingerer(const Fretboard& board, const HandrixOptions& options = {});
  ~LiveFingerer();
  LiveFingerer(const LiveFingerer&) = delete;
  LiveFingerer& operator=(const LiveFingerer&) = delete;

  // Decides string, fret, left finger, hand position and right finger for a note starting at
  // `time_s` (seconds, non-decreasing). A pitch outside the guitar's range comes back with fret -1.
  // With `reach` (the live hands' state), a way the hands cannot press by reach->max_delay_s is
  // priced as the wrong note it would sound, one they press later as the delay it adds: the note
  // under the fingers as they are is preferred, a stretch before a shift.
  NoteFingering on_note(int pitch, double time_s, int velocity = 80, const LiveReach* reach = nullptr);
  // With live_revise_chord: the current chord's notes so far have sounded; the notes still to come
  // are placed around them and they are no longer revised.
  void pin_chord();
  // Whether a note at `time_s` would join the current chord (within the chord tolerance of its
  // first note, a string left for it).
  bool joins_chord(double time_s) const;
  // The note stops sounding: its string is free again and its finger may lift.
  void on_note_off(int pitch, double time_s);
  void reset();

  int hand_position() const;
  // With HandrixOptions::live_revise_chord: the notes of the current chord in arrival order as
  // the last on_note left them (k < chord_size()); chord_size() is 0 when revision is off.
  int chord_size() const;
  NoteFingering chord_note(int k) const;
  // The chord note that chord note k sounds with: k itself, or with live_as_played the first of
  // its pitch when k is a unison copy (one string: no stroke of its own); -1 when k is not a note
  // of the current chord.
  int chord_lead(int k) const;
  // With live_as_played and a reach: whether the chord as last re-solved is played whole, held by
  // one hand and pressed within the max delay (no note left out).
  bool chord_fits() const;
  // Forgets the current chord's notes (the hand as before it), to play them again one by one.
  void restart_chord();
  // Why the last on_note could not be played well (a chord no hand can hold as its notes came),
  // naming the note and time; "" when it could.
  const char* last_warning() const;

 private:
  struct Impl;
  Impl* impl_;
};

}  // namespace gtr::fingering
