#include <algorithm>
#include <cmath>
#include <numbers>
#include <utility>

#include "motion_schedule.h"

namespace gtr::ik {

namespace {

std::size_t u(int i) { return static_cast<std::size_t>(i); }

// (finger, index in schedule.presses) of the presses one event adds.
using EventPresses = std::vector<std::pair<int, std::size_t>>;
// Per string (index 1..6) the onsets of its notes, sorted, with their frets.
using StringOnsets = std::array<std::vector<std::pair<double, int>>, kStrings + 1>;

// One event's fret targets and presses (a barre: one press of the index, its tip on the barre's
// lowest-pitched string, for all its strings; a finger's two notes at one fret on neighbouring
// strings: one press of its pad between them, Press::two_strings); `hand_fret`, `hand_blend`: the
// hand once arrived.
EventPresses add_event_presses(const Score& score, const fingering::Plan& plan, const std::vector<std::size_t>& event,
                               double arrival, double hand_fret, double hand_blend, const Fretboard& board,
                               const MotionOptions& o, MotionSchedule& schedule,
                               std::vector<Motion::FretTarget>& fret_targets) {
  const std::size_t n_notes = std::min(score.notes.size(), plan.notes.size());
  const double onset = score.notes[event[0]].onset_s;
  EventPresses in_event;
  auto finger_of = [](const fingering::NoteFingering& f) {
    return f.finger >= 1 && f.finger <= 4 ? f.finger : std::clamp(f.fret - std::max(1, f.hand_position) + 1, 1, 4);
  };
  // Each finger's fretted notes of the event (how many, at which frets, on which strings), and the
  // barre's fret and lowest-pitched string.
  std::array<int, kFingers> count{}, fret_lo{}, fret_hi{}, string_lo{}, string_hi{};
  int barre_fret = -1, barre_string = 0;
  for (std::size_t idx : event) {
    if (idx >= n_notes || plan.notes[idx].fret <= 0) continue;
    const auto& f = plan.notes[idx];
    const std::size_t k = u(finger_of(f));
    const bool first = count[k]++ == 0;
    fret_lo[k] = first ? f.fret : std::min(fret_lo[k], f.fret), fret_hi[k] = std::max(fret_hi[k], f.fret);
    string_lo[k] = first ? f.string : std::min(string_lo[k], f.string);
    string_hi[k] = std::max(string_hi[k], f.string);
    if (f.barre && (f.finger == 1 || f.finger == 0) && f.string > barre_string)
      barre_fret = f.fret, barre_string = f.string;
  }
  auto two_strings = [&](int finger) {
    const std::size_t k = u(finger);
    return count[k] == 2 && fret_lo[k] == fret_hi[k] && string_hi[k] - string_lo[k] == 1;
  };
  for (std::size_t idx : event) {
    if (idx >= n_notes) continue;
    const auto& f = plan.notes[idx];
    if (f.fret <= 0) continue;
    const int finger = finger_of(f);
    const bool two = two_strings(finger);
    const bool barre = !two && f.barre && f.fret == barre_fret && finger == 1;
    const Note& note = score.notes[idx];
    fret_targets.push_back({finger, f.string, f.fret, onset, note.onset_s + note.duration_s, barre, hand_fret,
                            hand_blend, 0.0, 0.0, arrival, -1e9, 0.0, false});
    if (barre || two) {
      auto it = std::find_if(in_event.begin(), in_event.end(), [&](auto& p) {
        const Press& q = schedule.presses[u(p.first)][p.second];
        return p.first == finger && (barre ? q.barre : q.two_strings);
      });
      if (it != in_event.end()) {
        Press& b = schedule.presses[u(finger)][it->second];
        b.end = std::max(b.end, note.onset_s + note.duration_s);
        b.targets.push_back(fret_targets.size() - 1);
        continue;
      }
    }
    const int string = barre ? barre_string : two ? string_hi[u(finger)] : f.string;
    Vec2mm pp = board.press_point(string, f.fret);
    if (two) {
      const Vec2mm other = board.press_point(string - 1, f.fret);
      pp = {0.5 * (pp.x + other.x), 0.5 * (pp.y + other.y)};
    }
    Press p{finger, string, f.fret, barre, pp.x, pp.y, 0, 0, 0, 0, onset, note.onset_s + note.duration_s};
    p.two_strings = two;
    p.targets.push_back(fret_targets.size() - 1);
    p.pressed_at = std::max(onset - o.press_lead_s, arrival + std::max(0.0, o.press_s - o.press_during_shift_s));
    p.press_start = p.pressed_at - o.press_s;
    schedule.presses[u(finger)].push_back(p);
    in_event.emplace_back(finger, schedule.presses[u(finger)].size() - 1);
  }
  return in_event;
}

// Collisions: pads on neighbouring strings may not overlap; the lower-pitched string's finger
// gives way toward the nut, inside its own fret. High strings first, so shifts cascade.
void keep_pads_apart(EventPresses& in_event, const Fretboard& board, const Scene& scene, const MotionOptions& o,
                     MotionSchedule& schedule) {
  const double r = o.fingertip_radius_mm;
  auto press = [&](const std::pair<int, std::size_t>& k) -> Press& { return schedule.presses[u(k.first)][k.second]; };
  std::sort(in_event.begin(), in_event.end(), [&](auto& a, auto& b) { return press(a).string < press(b).string; });
  for (std::size_t a = 0; a < in_event.size(); ++a)
    for (std::size_t b = a + 1; b < in_event.size(); ++b) {
      const Press& hi = press(in_event[a]);
      Press& lo = press(in_event[b]);
      if (hi.finger == lo.finger || lo.string - hi.string != 1) continue;
      const double dx = std::abs(hi.x_mm - lo.x_mm), dy = hi.y_mm - lo.y_mm;
      if (dx * dx + dy * dy >= 4 * r * r) continue;
      const double need = std::sqrt(std::max(0.0, 4 * r * r - dx * dx));
      const double floor_y = scene.fret_y_mm(lo.fret - 1) + 1.0;
      lo.y_mm = std::max(floor_y, std::min(lo.y_mm, hi.y_mm - need));
      lo.x_mm = board.string_x_mm(lo.string, lo.y_mm);
    }
}

// Whether the hand stays at its fret over [from, to] (a change of the wrist's blend alone moves no
// finger off its fret).
bool hand_stays(const MinJerkTrack<glm::dvec2>& hand, double from, double to) {
  for (auto h = hand.after(from); h != hand.keys().end() && h->t0 <= to; ++h)
    if (std::abs(h->to.x - h->from.x) > 1e-9) return false;
  return true;
}

// A note repeated by the same finger at the same fret of the same string (a repeated chord) with no
// time to lift and come down again in between is one press held through both: the pluck sounds the
// string again, as a player's finger stays down; lifting and pressing again could only make the
// second note late. (With time to spare the finger lifts after the note, which damps it, and comes
// down again.) `list`: one finger's presses, sorted by press_start.
void hold_repeated_notes(std::vector<Press>& list, const StringOnsets& string_onsets,
                         const std::vector<double>& all_onsets, const MinJerkTrack<glm::dvec2>& hand,
                         const MotionOptions& o) {
  std::size_t n = 0;
  double chain_onset = 0.0;  // the last note list[n - 1] holds on through
  const double repress_s = 0.017 + o.lift_s + o.limits.finger_travel_s(0.0) + o.press_s + o.press_lead_s;
  for (std::size_t k = 0; k < list.size(); ++k) {
    if (n > 0 && o.hold_repeated_notes) {
      Press& held = list[n - 1];
      const Press& p = list[k];
      // The string's very next note (a finger on a lower fret under a trill on its string lifts).
      const auto& on = string_onsets[u(p.string)];
      const auto nx = std::upper_bound(on.begin(), on.end(), std::pair{chain_onset + 1e-6, -1});
      // (Alone on its string at that onset: two notes planned on one string at once are not a repeat.)
      const bool next_on_string = nx != on.end() && std::abs(nx->first - p.onset) < 1e-6 &&
                                  (nx + 1 == on.end() || std::abs((nx + 1)->first - p.onset) >= 1e-6) &&
                                  (nx == on.begin() || std::abs((nx - 1)->first - chain_onset) >= 1e-6 ||
                                   nx - 1 == on.begin() || std::abs((nx - 2)->first - chain_onset) >= 1e-6);
      // And no other note at all in between (a repeated note or chord): with others between, the
      // palm moves for them and would drag the held finger.
      const auto na = std::upper_bound(all_onsets.begin(), all_onsets.end(), chain_onset + 1e-6);
      const bool next_at_all = na != all_onsets.end() && std::abs(*na - p.onset) < 1e-6;
      const bool same = p.string == held.string && p.fret == held.fret && p.barre == held.barre &&
                        p.two_strings == held.two_strings && next_on_string && next_at_all;
      // No time: the onsets closer than the shortest hold, a lift, a transit and a press take.
      const bool no_time = p.onset > chain_onset + 1e-6 && p.onset - chain_onset < repress_s;
      if (same && no_time && hand_stays(hand, chain_onset, p.onset)) {
        held.end = std::max(held.end, p.end);
        held.targets.insert(held.targets.end(), p.targets.begin(), p.targets.end());
        chain_onset = p.onset;
        continue;
      }
    }
    chain_onset = list[k].onset;
    if (n != k) list[n] = std::move(list[k]);
    ++n;
  }
  list.resize(n);
}

// When each of one finger's presses lifts: after its note, but off the string before the string's
// next pluck, when the hand leaves for another fret, and in time for the finger's next press (which
// starts late when even that is not enough: its note is then late, and the motion shows it).
void time_releases(std::vector<Press>& list, const StringOnsets& string_onsets, const MinJerkTrack<glm::dvec2>& hand,
                   const MotionOptions& o) {
  for (std::size_t k = 0; k < list.size(); ++k) {
    Press& p = list[k];
    // Whatever cuts a note short, it is still pressed when its string is plucked, and a lift takes
    // at least 12 ms (a finger is no faster).
    const double hold_until = std::max(p.pressed_at, p.onset) + 0.005;
    const double min_end = hold_until + 0.012;
    p.release_start = std::max(p.end, p.pressed_at);
    p.release_end = p.release_start + o.lift_s;
    // Off the string (lifted) before that string's next pluck; the strings a barre or a pad covers too.
    for (int s = p.barre ? 1 : p.two_strings ? p.string - 1 : p.string; s <= p.string; ++s) {
      const auto& on = string_onsets[u(s)];
      auto nx = std::upper_bound(on.begin(), on.end(), std::pair{p.onset + 1e-6, -1});
      while (nx != on.end() && nx->second >= p.fret && nx->first < p.release_end) ++nx;
      if (nx != on.end() && nx->first < p.release_end) p.release_end = std::max(min_end, nx->first - 0.005);
    }
    // The hand leaving for another fret (a change of the wrist's blend alone does not: the fingers
    // follow it).
    for (auto h = hand.after(p.onset); h != hand.keys().end() && h->t0 < p.release_end; ++h)
      if (std::abs(h->to.x - h->from.x) > 1e-9) {
        p.release_end = std::max(min_end, h->t0);
        break;
      }
    if (k + 1 < list.size()) {
      // The same finger's next press: it travels between the two hover points no faster than a
      // fingertip moves (finger_travel_s).
      Press& next = list[k + 1];
      const double travel = o.limits.finger_travel_s(std::hypot(next.x_mm - p.x_mm, next.y_mm - p.y_mm));
      p.release_end = std::min(p.release_end, std::max(min_end, next.press_start - travel));
      if (next.press_start < p.release_end + travel) {
        const double late = p.release_end + travel - next.press_start;
        next.press_start += late;
        next.pressed_at += late;
      }
    }
    p.release_start = std::clamp(p.release_end - o.lift_s, hold_until, p.release_end);
  }
}

}  // namespace

void plan_presses(const Score& score, const fingering::Plan& plan, const std::vector<std::vector<std::size_t>>& events,
                  const std::vector<double>& event_arrival, const Fretboard& board, const Scene& scene,
                  const MotionOptions& o, MotionSchedule& schedule, std::vector<Motion::FretTarget>& fret_targets) {
  const std::size_t n_notes = std::min(score.notes.size(), plan.notes.size());
  for (std::size_t e = 0; e < events.size(); ++e) {
    const double onset = score.notes[events[e][0]].onset_s;
    const glm::dvec2 h =
        schedule.hand.at(std::max(onset, event_arrival[e]), schedule.hand.front().from);  // once arrived
    EventPresses in_event =
        add_event_presses(score, plan, events[e], event_arrival[e], h.x, h.y, board, o, schedule, fret_targets);
    keep_pads_apart(in_event, board, scene, o, schedule);
  }
  // Onsets per string: a finger still on a string when it is plucked again would change the note.
  // (A finger may stay when the next note on its string is higher: the higher fret sounds.)
  StringOnsets string_onsets;
  for (std::size_t i = 0; i < n_notes; ++i)
    string_onsets[u(std::clamp(plan.notes[i].string, 1, kStrings))].emplace_back(score.notes[i].onset_s,
                                                                                 plan.notes[i].fret);
  for (auto& v : string_onsets) std::sort(v.begin(), v.end());
  std::vector<double> all_onsets;
  all_onsets.reserve(n_notes);
  for (std::size_t i = 0; i < n_notes; ++i) all_onsets.push_back(score.notes[i].onset_s);
  std::sort(all_onsets.begin(), all_onsets.end());
  for (auto& list : schedule.presses) {
    std::stable_sort(list.begin(), list.end(),
                     [](const Press& a, const Press& b) { return a.press_start < b.press_start; });
    hold_repeated_notes(list, string_onsets, all_onsets, schedule.hand, o);
  }
  // Each fret target's press, from the targets the presses carry.
  schedule.fret_target_press.assign(fret_targets.size(), {0, 0});
  for (std::size_t f = 0; f < kFingers; ++f)
    for (std::size_t k = 0; k < schedule.presses[f].size(); ++k)
      for (const std::size_t t : schedule.presses[f][k].targets)
        schedule.fret_target_press[t] = {static_cast<int>(f), k};
  for (auto& list : schedule.presses) time_releases(list, string_onsets, schedule.hand, o);
  for (std::size_t i = 0; i < fret_targets.size(); ++i) {
    const auto [finger, k] = schedule.fret_target_press[i];
    const Press& p = schedule.presses[u(finger)][k];
    fret_targets[i].pressed_at_s = p.pressed_at;
    fret_targets[i].released_s = p.release_end;
  }
}

void lift_held_off_palm_moves(const MinJerkTrack<PalmPose>& palm, const MotionOptions& o, MotionSchedule& schedule,
                              std::vector<Motion::FretTarget>& fret_targets) {
  // How far the palm may move under a held fingertip before it slides off its spot: the finger's
  // plane follows the press point no faster than the abduction turns (plan_held_planes), so the
  // fingertip goes with the palm across the strings; a palm sinking toward the board holds a
  // lifting finger down on them (the built-in piece with the finger pass, 16.98 s). A turn counts
  // at a fingertip's distance from the wrist.
  constexpr double kPalmDragMm = 1.0, kTurnArmMm = 100.0, kStep = 0.0025;
  auto drift = [&](const PalmPose& a, const PalmPose& b) {
    const PalmPose d = b - a;
    return glm::length(d.offset) + kTurnArmMm * glm::length(d.turn) * std::numbers::pi / 180.0;
  };
  const auto& keys = palm.keys();
  for (int f = 1; f < kFingers; ++f)
    for (Press& p : schedule.presses[u(f)]) {
      const double hold_until = std::max(p.pressed_at, p.onset) + 0.005;
      if (p.release_start <= hold_until) continue;
      // The palm's moves starting during the hold toward an event the press is not held through
      // (one held through it was placed for with the held finger: plan_palm).
      auto k = std::upper_bound(keys.begin(), keys.end(), p.onset,
                                [](double v, const MinJerkKey<PalmPose>& key) { return v < key.t0; });
      for (; k != keys.end() && k->t0 < p.release_start; ++k) {
        if (p.release_start > k->t1 + o.press_lead_s + 1e-9) continue;
        const PalmPose from = palm.at(k->t0, PalmPose{});
        double lift_at = -1.0;
        for (double t = k->t0; t < p.release_start + kStep; t += kStep)
          if (drift(from, palm.at(std::min(t, p.release_start), PalmPose{})) > kPalmDragMm) {
            lift_at = t;
            break;
          }
        if (lift_at < 0.0) continue;
        // Off the string (the pad a few ms into its lift) by the time the palm has moved that far.
        p.release_start = std::max(hold_until, std::min(p.release_start, lift_at - 0.005));
        p.release_end = std::min(p.release_end, p.release_start + o.lift_s);
        break;
      }
      for (const std::size_t t : p.targets) fret_targets[t].released_s = p.release_end;
    }
}

}  // namespace gtr::ik
