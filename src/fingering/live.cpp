// Live mode: each note decided on arrival from the past only (the hand now, the strings still
// sounding, the chord being built), with the same costs as the window mode at W = 1. Given the live
// hands' LiveReach (guitarist live), the costs also say what the hands can press in time: a way
// they cannot press within the max delay is priced as the wrong note it would sound, so the note
// under the fingers as they are wins and a stretch (the finger offset costs) beats a shift.
#include <algorithm>
#include <cstdio>
#include <limits>
#include <tuple>
#include <vector>

#include "cost_model.h"
#include "right_hand.h"

namespace gtr::fingering {

namespace {
// Pitch classes for the warnings, written into the fingerer's fixed buffer (a live decision does
// not allocate; note_name returns a string).
constexpr const char* kPitchNames[] = {"C", "C#", "D", "D#", "E", "F", "F#", "G", "G#", "A", "A#", "B"};
}  // namespace

using detail::CostModel;
using detail::HandState;

struct LiveFingerer::Impl {
  Impl(const Fretboard& board, const HandrixOptions& o) : model(board, o.hand), options(o) {
    voicings.reserve(kMaxVoicings);
  }
  // Six notes on six distinct strings: at most 6! ways, plus the doubled fallback.
  static constexpr std::size_t kMaxVoicings = 721;

  CostModel model;
  HandrixOptions options;
  HandState hand;
  detail::RightHand right;
  // The event being built: notes whose onsets lie within the chord tolerance of its first note.
  double event_onset_s = -1e300;
  int event_c = 0;
  unsigned event_strings = 0;  // bit s
  unsigned event_fingers = 0;  // bit i
  int event_barre_fret = 0;    // fret of the index in this event (for a barre), 0 = none
  int event_notes = 0;
  int event_stopped = 0;                      // stopped notes in this event
  double event_ymin = 0.0, event_ymax = 0.0;  // their press points along the neck (mm)
  std::array<int, kStrings> event_string_list{};
  std::array<std::int8_t, 128> string_of_pitch{};  // sounding string per pitch, 0 = silent
  // Chord revision (HandrixOptions::live_revise_chord): the hand before the event, its pitches
  // in arrival order, and the event as last re-solved.
  HandState before_event;
  static constexpr int kKeys = LiveFingerer::kMaxChordKeys;
  std::array<int, kKeys> event_pitch{};
  std::array<NoteFingering, kKeys> event_fing{};
  // live_as_played: the note each chord note sounds with (itself, or the first of its pitch: a
  // unison copy), and whether its hand could press it in time (reach) when it was placed.
  std::array<std::int8_t, kKeys> event_lead{};
  std::array<bool, kKeys> event_late{};
  bool fits = true;  // chord_fits()
  int max_keys() const { return options.live_revise_chord && options.live_as_played ? kKeys : kStrings; }
  std::vector<detail::Voicing> voicings;  // capacity reserved once: never reallocates
  std::array<char, 160> warning{};        // last_warning(), fixed storage
  int pinned = 0;                         // the current chord's first notes that have sounded (pin_chord)
  // LiveReach prices (see reach_cost).
  // LiveReach prices (reach_cost). live_sweep over the 60 classtab-midi files at --max-delay 50
  // (hit %, all files / without avrv356p): no prices 95.54 / 97.54 (the note-by-note mode before them);
  // 20 + 200/s late, 20/s delay: 97.52 / 99.23; 50 + 200/s, 100/s: 97.73 / 99.35; 50 + 200/s,
  // 200/s: 97.74 / 99.36 (the same at 500/s and 1000/s); 3000/s: 97.15 / 99.06 (stays too long).
  static constexpr double kLateCost = 50.0;
  static constexpr double kLateCostPerS = 200.0;
  static constexpr double kDelayCostPerS = 200.0;
  // A chord no hand holds (live_as_played): which note to leave out. Leaving out the highest or
  // lowest (the melody, the bass) costs this more, as a guitarist keeps them (live_sweep, all files
  // / 45 s: 0 98.15 / 98.66, 10 98.11 / 98.63, 30 98.13 / 98.63). Leaving a note out also where
  // the chord is held but only too far away (priced as one late note against each stopped note it
  // sounds wrong) keeps the hand where it is while the melody runs away: 97.43 / 97.98. A chord
  // played whole with its note left out, not note by note: 98.07 -> 98.11 %.
  static constexpr double kOuterVoiceCost = 10.0;
  // A note left out takes its unison copies with it: each costs this more, so the note with the
  // fewest keys goes (live_sweep, all files / --spread 5: 0 98.10 / 97.70, 10 98.14 / 97.70,
  // 100 98.20 / 97.72).
  static constexpr double kCopyCost = 100.0;

  void reset() {
    hand = HandState{};
    before_event = HandState{};
    right.reset();
    event_onset_s = -1e300;
    event_c = 0;
    event_strings = event_fingers = 0;
    event_barre_fret = event_notes = event_stopped = 0;
    pinned = 0;
    string_of_pitch.fill(0);
  }

  double cut_cost(int s, double t) const {
    return hand.ringing_until_s[static_cast<std::size_t>(s)] > t ? options.hand.cut_sustain_cost : 0.0;
  }

  NoteFingering on_note(int pitch, double t, const LiveReach* reach) {
    NoteFingering out;
    warning[0] = '\0';
    std::array<StringFret, kStrings> cands{};
    const int n = (pitch >= 0 && pitch < 128) ? model.candidates(pitch, cands) : 0;
    if (n == 0) {
      out.fret = -1;
      return out;
    }
    const HandModel& hm = options.hand;
    const bool in_chord = t - event_onset_s <= options.chord_tolerance_s && event_notes < max_keys();
    if (options.live_revise_chord) return on_note_revising(pitch, t, in_chord, reach);
    double best = std::numeric_limits<double>::infinity();
    int best_s = cands[0].string, best_f = cands[0].fret, best_c = std::max(1, hand.c), best_finger = 0;
    bool best_barre = false;
    for (int k = 0; k < n; ++k) {
      const int s = cands[static_cast<std::size_t>(k)].string, f = cands[static_cast<std::size_t>(k)].fret;
      const bool taken = in_chord && (event_strings & (1u << s));
      const double base =
          (taken ? hm.large_cost : 0.0) + cut_cost(s, t) + hm.string_cost[static_cast<std::size_t>(s - 1)] +
          (in_chord || hand.top_string == 0 ? 0.0 : hm.top_string_change_cost * std::abs(hand.top_string - s));
      int lo = 1, hi = model.positions();
      if (in_chord) {
        lo = hi = event_c;
      } else if (f > 0) {
        lo = std::max(1, f - detail::kFingers + 1);
        hi = std::min(model.positions(), f + 1);
      }
      for (int c = lo; c <= hi; ++c) {
        double shift = in_chord ? 0.0 : model.shift_cost(hand.c, c);
        if (!in_chord && hand.c > 0 && hand.c != c && t - event_onset_s < hm.quick_shift_gap_s)
          shift += hm.quick_shift_cost;
        double cost = base + shift + (in_chord ? 0.0 : model.position_cost(c)) + model.string_band_cost(s, c);
        int finger = 0;
        bool barre = false;
        if (f == 0) {
          cost += model.open_cost(c);
        } else {
          double fc = std::numeric_limits<double>::infinity();
          for (int i = 1; i <= detail::kFingers; ++i) {
            if (in_chord && (event_fingers & (1u << i))) continue;
            double g = model.finger_cost(i, c, s, f) + hm.press_cost + hm.finger[static_cast<std::size_t>(i - 1)].use;
            const auto spot = hand.spot[static_cast<std::size_t>(i - 1)];
            g += model.finger_move_cost(spot, detail::spot_code(s, f));
            if (g < fc) fc = g, finger = i;
          }
          // The index already down at this fret in this chord can lie flat: a barre.
          if (in_chord && event_barre_fret == f && (event_fingers & 2u)) {
            const double g = hm.barre_cost + hm.barre_per_string + model.finger_cost(1, c, s, f) + hm.finger[0].use;
            if (g < fc) fc = g, finger = 1, barre = true;
          }
          if (finger == 0) fc = hm.large_cost, finger = detail::kFingers;  // no finger left
          // The stretch to the chord's other stopped notes must fit the hand.
          if (in_chord && event_stopped > 0) {
            const double y = model.stopped_y_mm(f);
            if (std::max(y, event_ymax) - std::min(y, event_ymin) > hm.span_mm()) fc += hm.large_cost;
          }
          cost += fc;
        }
        if (cost < best)
          std::tie(best, best_s, best_f, best_c, best_finger, best_barre) = std::tie(cost, s, f, c, finger, barre);
      }
    }
    if (!in_chord) {
      event_onset_s = t;
      event_c = best_c;
      event_strings = event_fingers = 0;
      event_barre_fret = 0;
      event_notes = 0;
      event_stopped = 0;
    }
    if (best_f > 0) {
      const double y = model.stopped_y_mm(best_f);
      event_ymin = event_stopped == 0 ? y : std::min(event_ymin, y);
      event_ymax = event_stopped == 0 ? y : std::max(event_ymax, y);
      ++event_stopped;
    }
    event_strings |= 1u << best_s;
    if (best_finger > 0) event_fingers |= 1u << best_finger;
    if (best_finger == 1) event_barre_fret = best_f;
    event_string_list[static_cast<std::size_t>(event_notes++)] = best_s;
    // The hand after this note.
    hand.c = best_c;
    hand.top_string = in_chord ? std::min(hand.top_string, best_s) : best_s;
    hand.ringing_until_s[static_cast<std::size_t>(best_s)] = std::numeric_limits<double>::infinity();
    for (int i = 0; i < detail::kFingers; ++i) {
      auto& sp = hand.spot[static_cast<std::size_t>(i)];
      if (sp >= 0 && (sp >> 5) == best_s) sp = -1;  // fingers on this string lift
    }
    if (best_finger > 0) hand.spot[static_cast<std::size_t>(best_finger - 1)] = detail::spot_code(best_s, best_f);
    string_of_pitch[static_cast<std::size_t>(pitch)] = static_cast<std::int8_t>(best_s);

    if (best >= hm.large_cost) {
      std::snprintf(warning.data(), warning.size(),
                    "%s%d at %.3f s: no string, finger or stretch left for it in its chord (decided note by note); "
                    "least bad fingering",
                    kPitchNames[pitch % 12], pitch / 12 - 1, event_onset_s);
    }
    out.string = best_s;
    out.fret = best_f;
    out.finger = best_finger;
    out.hand_position = best_c;
    out.barre = best_barre;
    out.cost = best;
    // Right hand: a chord note takes the next finger up from the chord's notes so far.
    if (event_notes == 1) {
      out.pluck = right.single(best_s);
    } else {
      std::array<PluckFinger, kStrings> pl{};
      detail::RightHand probe;  // re-plan the chord so far; keep the newest note's finger
      probe.chord(event_string_list.data(), event_notes, pl.data());
      out.pluck = pl[static_cast<std::size_t>(event_notes - 1)];
    }
    return out;
  }

  // The chord so far re-solved as one event, as the window mode plays an event (W = 1): every
  // voicing of its pitches at every hand position, from the hand as it was before the event. The
  // earlier notes of the chord may move; chord_note(k) gives them. Decides from the past only.
  // With live_as_played, see HandrixOptions: unison copies, notes left out, late notes let go.
  NoteFingering on_note_revising(int pitch, double t, bool in_chord, const LiveReach* reach) {
    if (!in_chord) {
      before_event = hand;
      event_onset_s = t;
      event_notes = 0;
      pinned = 0;
    }
    const bool played = options.live_as_played;
    const int kn = event_notes++;
    const auto kns = static_cast<std::size_t>(kn);
    event_pitch[kns] = pitch;
    event_lead[kns] = static_cast<std::int8_t>(kn);
    event_late[kns] = false;
    event_fing[kns] = NoteFingering{};
    if (played) {
      int lead = -1;
      for (int k = 0; k < kn; ++k)
        if (event_pitch[static_cast<std::size_t>(k)] == pitch) {
          lead = event_lead[static_cast<std::size_t>(k)];
          break;
        }
      if (lead >= 0) {  // a unison copy: one string, one press, sounding with its first note
        event_lead[kns] = static_cast<std::int8_t>(lead);
        event_fing[kns] = event_fing[static_cast<std::size_t>(lead)];
        return event_fing[kns];
      }
    }
    Solved s = solve(reach, played && kn > 0);
    if (played && reach && kn > pinned && s.best >= options.hand.large_cost && s.na >= 2) {
      // Two or more notes still to sound and no hand holds the chord: the one a guitarist omits,
      // if one hand then holds the rest in time (the melody, highest, and the bass, lowest, kept
      // before an inner voice).
      int hi = -1, lo = -1;
      for (int j = 0; j < s.na; ++j) {
        const int k = s.idx[static_cast<std::size_t>(j)];
        if (hi < 0 || event_pitch[static_cast<std::size_t>(k)] > event_pitch[static_cast<std::size_t>(hi)]) hi = k;
        if (lo < 0 || event_pitch[static_cast<std::size_t>(k)] < event_pitch[static_cast<std::size_t>(lo)]) lo = k;
      }
      double best = std::numeric_limits<double>::infinity();
      int out = -1;
      Solved kept;
      for (int j = 0; j < s.na; ++j) {
        const int k = s.idx[static_cast<std::size_t>(j)];
        if (k < pinned) continue;
        Solved d = solve(reach, true, 1u << k);
        const bool in_time = d.pick.v.fretted == 0 || reach->delay(d.pick.c) <= reach->max_delay_s;
        int copies = 0;  // keys doubling it: left out with it
        for (int i = k + 1; i < event_notes; ++i) copies += event_lead[static_cast<std::size_t>(i)] == k;
        const double m = d.best + (k == hi || k == lo ? kOuterVoiceCost : 0.0) + kCopyCost * copies;
        if (d.best < options.hand.large_cost && in_time && m < best) best = m, out = k, kept = d;
      }
      if (out >= 0) {
        NoteFingering& f = event_fing[static_cast<std::size_t>(out)];
        f = NoteFingering{};
        f.fret = -1;
        f.unplayable = detail::unplayable_reason(s.pick.v);
        s = kept;
      }
    }
    // Nothing keeps the sounded notes where they are (no position of theirs places the new one):
    // re-solved as a whole, moving them, unless no string is left for it at all.
    if (played && kn > 0 && s.best == std::numeric_limits<double>::infinity() && s.na > 0 && has_free_string(pitch, s))
      s = solve(reach, false);
    if (played && kn > 0 && s.best >= options.hand.large_cost) {
      // No hand holds the new note with the chord as it sounds: a guitarist leaves it out.
      const Unplayable why = s.best == std::numeric_limits<double>::infinity() ? Unplayable::kStrings
                                                                               : detail::unplayable_reason(s.pick.v);
      event_fing[kns].fret = -1;
      event_fing[kns].unplayable = why;
      s = solve(reach, false);
      apply(s, reach);
      event_fing[kns] = NoteFingering{};
      event_fing[kns].fret = -1;
      event_fing[kns].unplayable = why;
      fits = false;
      std::snprintf(warning.data(), warning.size(), "%s%d at %.3f s: left out of its chord (%s)",
                    kPitchNames[pitch % 12], pitch / 12 - 1, event_onset_s,
                    why == Unplayable::kStrings ? "no string left"
                    : why == Unplayable::kSpan  ? "beyond the hand's span"
                                                : "no finger left");
      return event_fing[kns];
    }
    apply(s, reach);
    bool whole = s.best < options.hand.large_cost &&
                 (!reach || s.pick.v.fretted == 0 || reach->delay(s.pick.c) <= reach->max_delay_s);
    fits = whole;
    if (s.best >= options.hand.large_cost) {
      std::snprintf(warning.data(), warning.size(),
                    "%s%d at %.3f s: no hand can play its chord as it stands; least bad fingering",
                    kPitchNames[pitch % 12], pitch / 12 - 1, event_onset_s);
    }
    return event_fing[kns];
  }

  // The notes a re-solve places (index k of the event per voicing note) and its pick.
  struct Solved {
    int na = 0;
    std::array<int, kStrings> idx{};
    unsigned taken = 0;  // strings (bit s-1) of sounded notes the re-solve leaves where they are
    double best = std::numeric_limits<double>::infinity();
    detail::Option pick;
  };

  // `strict`: only ways that keep the sounded notes (no least-bad fallback moving them).
  // `drop`: a chord note (bit k) the re-solve tries without.
  Solved solve(const LiveReach* reach, bool strict, unsigned drop = 0) {
    const bool played = options.live_as_played;
    Solved s;
    std::array<int, kStrings> pitches{};
    for (int k = 0; k < event_notes; ++k) {
      const auto ks = static_cast<std::size_t>(k);
      if (played) {
        if (event_lead[ks] != k || event_fing[ks].fret < 0 || (drop & (1u << k))) continue;  // a copy, or left out
        if (k < pinned && event_late[ks]) {  // sounded wrong: its string is taken, the hand not held
          s.taken |= 1u << (event_fing[ks].string - 1);
          continue;
        }
      }
      if (s.na == kStrings) {  // a seventh pitch: no string left (the re-solve's caller leaves it out)
        s.best = std::numeric_limits<double>::infinity();
        s.na = 0;
        return s;
      }
      s.idx[static_cast<std::size_t>(s.na)] = k;
      pitches[static_cast<std::size_t>(s.na++)] = event_pitch[ks];
    }
    // Notes that have sounded keep their string and fret; with a stopped one among them the hand
    // stays where it is (moving would lift it).
    int pinned_c = 0;
    for (int j = 0; j < s.na; ++j) {
      const int k = s.idx[static_cast<std::size_t>(j)];
      if (k < pinned && event_fing[static_cast<std::size_t>(k)].fret > 0)
        pinned_c = event_fing[static_cast<std::size_t>(k)].hand_position;
    }
    if (s.na == 0) {  // every note sounded late or is left out: the hand heads where it was sent
      s.best = 0.0;
      s.pick.c = std::max(1, before_event.c);
      for (int k = 0; k < pinned; ++k)
        if (event_late[static_cast<std::size_t>(k)]) s.pick.c = event_fing[static_cast<std::size_t>(k)].hand_position;
      s.pick.v.top_string = static_cast<std::int8_t>(before_event.top_string);
      return s;
    }
    voicings.clear();
    model.voicings(pitches.data(), s.na, voicings);
    const unsigned ringing = detail::ringing_mask(before_event, event_onset_s);
    double best = std::numeric_limits<double>::infinity();
    detail::Option pick;
    detail::Option o;
    for (int pass = 0; pass < (strict ? 1 : 2) && best == std::numeric_limits<double>::infinity(); ++pass)
      for (const detail::Voicing& v : voicings) {
        if (pass == 0 && !keeps_pinned(v, s)) continue;  // pass 1: nothing kept them (least bad)
        int lo = 1, hi = model.positions();
        model.position_range(v, lo, hi);
        if (pass == 0 && pinned_c > 0) {
          lo = std::max(lo, pinned_c);
          hi = std::min(hi, pinned_c);
        } else if (reach && v.fretted == 0 && reach->hand_position > 0) {
          lo = hi = reach->hand_position;  // open strings only: the hand stays
        }
        o.v = v;
        const unsigned cuts = ringing & v.string_mask;
        const double cut = cuts ? options.hand.cut_sustain_cost * detail::strings_in(cuts) : 0.0;
        for (int c = lo; c <= hi; ++c) {
          // A lower bound of what this voicing costs here (each stopped note its cheapest finger,
          // the notes a barre could take at least one press), so most are never resolved.
          const double rc = reach_cost(reach, c, v);
          double bound =
              model.position_cost(c) + model.shift_cost(before_event.c, c) + cut + model.voicing_extra(v) + rc;
          double at_min = 0.0;
          int n_at_min = 0;
          for (int k = 0; k < v.n; ++k) {
            const int vs = v.string[static_cast<std::size_t>(k)], f = v.fret[static_cast<std::size_t>(k)];
            if (v.unison_copies & (1u << k)) continue;  // sounds with its first note
            bound += model.string_band_cost(vs, c);
            if (f == 0) {
              bound += model.open_cost(c);
              continue;
            }
            double g = model.finger_cost(1, c, vs, f) + options.hand.finger[0].use;
            for (int i = 2; i <= detail::kFingers; ++i)
              g = std::min(g,
                           model.finger_cost(i, c, vs, f) + options.hand.finger[static_cast<std::size_t>(i - 1)].use);
            g += options.hand.press_cost;
            if (f == v.fmin)
              at_min += g, ++n_at_min;
            else
              bound += g;
          }
          bound += n_at_min >= 2 ? std::min(at_min, options.hand.press_cost + std::min(0.0, options.hand.finger[0].use))
                                 : at_min;
          if (bound >= best) continue;
          o.c = c;
          o.fing = model.resolve(c, v);
          o.spot = {-1, -1, -1, -1};
          for (int k = 0; k < v.n; ++k) {
            const int fi = o.fing.finger[static_cast<std::size_t>(k)];
            if (fi > 0)
              o.spot[static_cast<std::size_t>(fi - 1)] =
                  detail::spot_code(v.string[static_cast<std::size_t>(k)], v.fret[static_cast<std::size_t>(k)]);
          }
          o.cost = o.fing.cost + model.voicing_extra(v);
          const double total = o.cost + rc + detail::context_cost(model, before_event, ringing, o, event_onset_s);
          if (total < best) best = total, pick = o;
        }
      }
    s.best = best;
    s.pick = pick;
    return s;
  }

  // The hand after the chord so far (its notes ring until their note-offs) and the chord's notes.
  void apply(const Solved& s, const LiveReach* reach) {
    const detail::Option& pick = s.pick;
    const int n = event_notes;
    hand = before_event;
    hand.c = pick.c;
    hand.top_string = pick.v.top_string;
    // Not the event's time (last_onset_s, fretted_c, last_press_s, as detail::advance keeps
    // them): with them the next event's too_fast / finger_too_fast / quick_shift_cost apply, and
    // that lost (guitarist eval live string % real / gap / legato 85.85 / 82.09 / 82.21 ->
    // 85.62 / 81.92 / 81.85; live_sweep 32,166 -> 32,167 hits, its first 45 s 14,081 -> 14,080):
    // the learned weights were fitted without them; the performer's reach prices carry the timing.
    // The strings the chord sounds, in its order (copies and notes left out take none of their own).
    std::array<int, kStrings> strings{};
    std::array<int, kStrings> string_note{};  // the chord note of strings[m]
    int ns = 0;
    for (int k = 0; k < n; ++k) {  // sounded late: still ringing where they were plucked
      const auto ks = static_cast<std::size_t>(k);
      if (!options.live_as_played || event_lead[ks] != k) continue;
      if (k < pinned && event_late[ks] && event_fing[ks].fret >= 0) {
        hand.ringing_until_s[static_cast<std::size_t>(event_fing[ks].string)] = std::numeric_limits<double>::infinity();
        string_of_pitch[static_cast<std::size_t>(event_pitch[ks])] = static_cast<std::int8_t>(event_fing[ks].string);
      } else if (event_fing[ks].fret < 0) {
        string_of_pitch[static_cast<std::size_t>(event_pitch[ks])] = 0;
      }
    }
    for (int j = 0; j < s.na; ++j) {
      const auto js = static_cast<std::size_t>(j);
      const int st = pick.v.string[js];
      hand.ringing_until_s[static_cast<std::size_t>(st)] = std::numeric_limits<double>::infinity();
      for (int i = 0; i < detail::kFingers; ++i) {
        auto& sp = hand.spot[static_cast<std::size_t>(i)];
        if (sp >= 0 && (sp >> 5) == st && sp != pick.spot[static_cast<std::size_t>(i)]) sp = -1;
      }
      string_of_pitch[static_cast<std::size_t>(event_pitch[static_cast<std::size_t>(s.idx[js])])] =
          static_cast<std::int8_t>(st);
    }
    for (int i = 0; i < detail::kFingers; ++i)
      if (pick.spot[static_cast<std::size_t>(i)] >= 0)
        hand.spot[static_cast<std::size_t>(i)] = pick.spot[static_cast<std::size_t>(i)];
    for (int j = 0; j < s.na; ++j) {
      const auto js = static_cast<std::size_t>(j);
      const int k = s.idx[js];
      NoteFingering& f = event_fing[static_cast<std::size_t>(k)];
      f.string = pick.v.string[js];
      f.fret = pick.v.fret[js];
      f.finger = pick.fing.finger[js];
      f.hand_position = pick.c;
      f.barre = pick.fing.barre && f.finger == 1;
      f.unplayable = Unplayable::kNone;
      f.cost = s.best / std::max(1, s.na);
      // Pressed too late for the hands where they are (they reach it past the max delay).
      if (k >= pinned)
        event_late[static_cast<std::size_t>(k)] = reach && f.fret > 0 && reach->delay(pick.c) > reach->max_delay_s;
    }
    for (int k = 0; k < n; ++k) {
      const auto ks = static_cast<std::size_t>(k);
      if (event_lead[ks] != k) {
        event_fing[ks] = event_fing[static_cast<std::size_t>(event_lead[ks])];
        event_late[ks] = event_late[static_cast<std::size_t>(event_lead[ks])];
      } else if (event_fing[ks].fret >= 0 && ns < kStrings) {
        string_note[static_cast<std::size_t>(ns)] = k;
        strings[static_cast<std::size_t>(ns++)] = event_fing[ks].string;
      }
    }
    std::array<PluckFinger, kStrings> pl{};
    if (ns == 1) {
      pl[0] = right.single(strings[0]);
    } else if (ns > 1) {
      detail::RightHand probe;
      probe.chord(strings.data(), ns, pl.data());
    }
    for (int m = 0; m < ns; ++m)
      event_fing[static_cast<std::size_t>(string_note[static_cast<std::size_t>(m)])].pluck =
          pl[static_cast<std::size_t>(m)];
    for (int k = 0; k < n; ++k)
      if (event_lead[static_cast<std::size_t>(k)] != k)
        event_fing[static_cast<std::size_t>(k)].pluck =
            event_fing[static_cast<std::size_t>(event_lead[static_cast<std::size_t>(k)])].pluck;
  }

  // Whether a string other than those the chord's other notes sound could play `pitch`.
  bool has_free_string(int pitch, const Solved& s) const {
    unsigned used = s.taken;
    for (int j = 0; j < s.na; ++j) {
      const auto k = static_cast<std::size_t>(s.idx[static_cast<std::size_t>(j)]);
      if (event_pitch[k] != pitch) used |= 1u << (event_fing[k].string - 1);
    }
    std::array<StringFret, kStrings> cands{};
    const int n = model.candidates(pitch, cands);
    for (int i = 0; i < n; ++i)
      if (!(used & (1u << (cands[static_cast<std::size_t>(i)].string - 1)))) return true;
    return false;
  }

  // The chord's sounded notes (pin_chord) as they sounded; none of the strings they leave taken.
  bool keeps_pinned(const detail::Voicing& v, const Solved& s) const {
    if (v.string_mask & s.taken) return false;
    for (int j = 0; j < s.na; ++j) {
      const auto k = static_cast<std::size_t>(s.idx[static_cast<std::size_t>(j)]);
      if (static_cast<int>(k) >= pinned) continue;
      if (v.string[static_cast<std::size_t>(j)] != event_fing[k].string ||
          v.fret[static_cast<std::size_t>(j)] != event_fing[k].fret)
        return false;
    }
    return true;
  }

  // What the live hands' timing adds to voicing v at position c: a stopped note they cannot press
  // within the max delay sounds wrong (priced above any choice of strings the learned costs make,
  // so a way the fingers reach wins), one they press later than at once is that much late.
  double reach_cost(const LiveReach* reach, int c, const detail::Voicing& v) const {
    if (!reach || v.fretted == 0) return 0.0;
    const double d = reach->delay(c);
    const double lacking = d - reach->max_delay_s;
    return lacking > 0.0 ? kLateCost + kLateCostPerS * lacking : kDelayCostPerS * d;
  }

  void on_note_off(int pitch, double t) {
    if (pitch < 0 || pitch >= 128) return;
    const int s = string_of_pitch[static_cast<std::size_t>(pitch)];
    if (s == 0) return;
    string_of_pitch[static_cast<std::size_t>(pitch)] = 0;
    hand.ringing_until_s[static_cast<std::size_t>(s)] = t;
    // A note of an earlier event ending while a chord is being gathered: the chord's re-solve
    // starts from the hand before it.
    bool in_event = false;
    for (int k = 0; k < event_notes; ++k) in_event = in_event || event_pitch[static_cast<std::size_t>(k)] == pitch;
    if (!in_event) before_event.ringing_until_s[static_cast<std::size_t>(s)] = t;
  }
};

LiveFingerer::LiveFingerer(const Fretboard& board, const HandrixOptions& options) : impl_(new Impl(board, options)) {}
LiveFingerer::~LiveFingerer() { delete impl_; }
NoteFingering LiveFingerer::on_note(int pitch, double time_s, int /*velocity: not used by the costs*/,
                                    const LiveReach* reach) {
  return impl_->on_note(pitch, time_s, reach);
}
bool LiveFingerer::joins_chord(double time_s) const {
  return time_s - impl_->event_onset_s <= impl_->options.chord_tolerance_s && impl_->event_notes < impl_->max_keys();
}
void LiveFingerer::pin_chord() { impl_->pinned = impl_->options.live_revise_chord ? impl_->event_notes : 0; }
void LiveFingerer::on_note_off(int pitch, double time_s) { impl_->on_note_off(pitch, time_s); }
void LiveFingerer::reset() { impl_->reset(); }
int LiveFingerer::hand_position() const { return impl_->hand.c; }
int LiveFingerer::chord_size() const { return impl_->options.live_revise_chord ? impl_->event_notes : 0; }
NoteFingering LiveFingerer::chord_note(int k) const {
  return impl_->event_fing[static_cast<std::size_t>(std::clamp(k, 0, Impl::kKeys - 1))];
}
bool LiveFingerer::chord_fits() const { return impl_->fits; }
void LiveFingerer::restart_chord() {
  impl_->hand = impl_->before_event;
  impl_->event_notes = 0;
  impl_->pinned = 0;
  impl_->fits = true;
}
int LiveFingerer::chord_lead(int k) const {
  if (k < 0 || k >= chord_size()) return -1;
  return impl_->event_lead[static_cast<std::size_t>(k)];
}
const char* LiveFingerer::last_warning() const { return impl_->warning.data(); }

Plan plan_live(const Score& score, const Fretboard& board, const HandrixOptions& options) {
  HandrixOptions revising = options;  // a whole plan can take the chord revisions
  revising.live_revise_chord = true;
  LiveFingerer live(board, revising);
  Plan plan;
  plan.method = Method::kLive;
  plan.notes.resize(score.notes.size());
  // Note-ons and note-offs in time order, offs first at equal times (a string re-plucked at the
  // moment its note ends cuts nothing).
  struct Ev {
    double t;
    int off;  // 0 = off, 1 = on
    std::size_t note;
  };
  std::vector<Ev> evs;
  evs.reserve(2 * score.notes.size());
  for (std::size_t i = 0; i < score.notes.size(); ++i) {
    evs.push_back({score.notes[i].onset_s, 1, i});
    evs.push_back({score.notes[i].onset_s + score.notes[i].duration_s, 0, i});
  }
  std::stable_sort(evs.begin(), evs.end(), [](const Ev& a, const Ev& b) {
    if (a.t != b.t) return a.t < b.t;
    return a.off < b.off;
  });
  std::vector<std::size_t> chord;  // score index of the current chord's k-th note
  chord.reserve(kStrings);
  for (const Ev& e : evs) {
    const Note& n = score.notes[e.note];
    if (e.off == 0)
      live.on_note_off(n.pitch, e.t);
    else {
      plan.notes[e.note] = live.on_note(n.pitch, n.onset_s, n.velocity);
      if (live.last_warning()[0] != '\0') plan.warnings.emplace_back(live.last_warning());
      // The chord's earlier notes as revised by its newest one.
      const int m = live.chord_size();
      for (int k = 0; k + 1 < m; ++k) plan.notes[chord[static_cast<std::size_t>(k)]] = live.chord_note(k);
      if (m >= 1) {
        if (static_cast<std::size_t>(m) > chord.size()) chord.resize(static_cast<std::size_t>(m));
        chord[static_cast<std::size_t>(m - 1)] = e.note;
      }
    }
  }
  return plan;
}

}  // namespace gtr::fingering
