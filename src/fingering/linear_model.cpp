#include "linear_model.h"

#include <cmath>
#include <cstdlib>
#include <utility>

namespace gtr::fingering::detail {

namespace {

// Feature indices, in model_weights() order.
enum : int {
  kAlpha = 0,                 // finger i's stretch toward the body (4)
  kBeta = kAlpha + kFingers,  // ... toward the nut (4)
  kUse = kBeta + kFingers,    // a note pressed by finger i (4)
  kPress = kUse + kFingers,
  kBarre,
  kBarrePerString,
  kHeight,
  kOpenInPosition,
  kOpen,
  kString,                                            // per string (6)
  kBand = kString + kStrings,                         // per position band
  kStringBand = kBand + kPositionBands,               // per string and position band
  kOffset = kStringBand + kStrings * kPositionBands,  // per finger and offset from its rest (5 each)
  kSpan = kOffset + kFingers * 5,
  kUnison,
  kShiftFixed,
  kShiftPerCm,
  kShiftBand,  // per band of the shift's length
  kQuickShift = kShiftBand + kShiftBands,
  kTopStringChange,
  kPhraseReach,  // per kReachEvents scale
  kTooFast = kPhraseReach + kReachScales,
  kTooFastPerS,
  kCutSustain,
  kFingerMove,
  kFingerSlide,
  kFingerCross,
  kCount
};

void add_finger(const CostModel& m, int finger, int c, int s, int f, double* phi) {
  phi[(m.forward(finger, c, s, f) ? kAlpha : kBeta) + finger - 1] += m.stretch(finger, c, s, f);
  phi[kUse + finger - 1] += 1.0;
  phi[kOffset + (finger - 1) * 5 + CostModel::offset(finger, c, f) + 2] += 1.0;
  phi[kPress] += 1.0;
}

void add_lacking(double lacking_s, double* phi) {
  if (lacking_s <= 0.0) return;
  phi[kTooFast] += 1.0;
  phi[kTooFastPerS] += lacking_s;
}

Weight weight(std::string name, double* value, bool non_negative = true, bool fitted = true, std::string group = {}) {
  return {std::move(name), value, non_negative, fitted, std::move(group)};
}

}  // namespace

std::size_t model_weight_count() { return kCount; }

std::vector<Weight> model_weights(HandModel& h) {
  std::vector<Weight> w(kCount);
  for (int i = 0; i < kFingers; ++i) {
    const std::string f = "finger" + std::to_string(i + 1) + ".";
    FingerParams& p = h.finger[static_cast<std::size_t>(i)];
    w[static_cast<std::size_t>(kAlpha + i)] = weight(f + "alpha", &p.alpha);
    w[static_cast<std::size_t>(kBeta + i)] = weight(f + "beta", &p.beta);
    w[static_cast<std::size_t>(kUse + i)] = weight(f + "use", &p.use, false);
  }
  w[kPress] = weight("press_cost", &h.press_cost);
  w[kBarre] = weight("barre_cost", &h.barre_cost);
  w[kBarrePerString] = weight("barre_per_string", &h.barre_per_string);
  w[kHeight] = weight("height_cost_per_cm", &h.height_cost_per_cm);
  w[kOpenInPosition] = weight("open_in_position_cost", &h.open_in_position_cost);
  w[kOpen] = weight("open_cost", &h.open_cost, false);
  static const char* bands[kPositionBands] = {"1", "2_3", "4_5", "6_7", "8_9", "10_12", "13_up"};
  for (int s = 0; s < kStrings; ++s) {
    const std::string name = "string" + std::to_string(s + 1);
    w[static_cast<std::size_t>(kString + s)] =
        weight(name + "_cost", &h.string_cost[static_cast<std::size_t>(s)], false, true, "string_cost");
    for (int b = 0; b < kPositionBands; ++b) {
      const auto i = static_cast<std::size_t>(s * kPositionBands + b);
      w[kStringBand + i] =
          weight(name + "_position" + bands[b] + "_cost", &h.string_band_cost[i], false, true, "string_band_cost");
    }
  }
  for (int b = 0; b < kPositionBands; ++b)
    w[static_cast<std::size_t>(kBand + b)] =
        weight(std::string("position") + bands[b] + "_cost", &h.position_band_cost[static_cast<std::size_t>(b)], false,
               true, "position_band_cost");
  static const char* offsets[5] = {"back2", "back1", "rest", "forward1", "forward2"};
  for (int i = 0; i < kFingers; ++i)
    for (int d = 0; d < 5; ++d) {
      const auto at = static_cast<std::size_t>(i * 5 + d);
      // Off its rest never cheaper than at rest: the hand's position is the motion's too, and a fit
      // free here moves the hand where its fingers cannot reach (the tabs give no hand position).
      w[kOffset + at] = weight("finger" + std::to_string(i + 1) + "." + offsets[d], &h.finger_offset_cost[at], true,
                               d != 2, "finger_offset_cost");
    }
  w[kSpan] = weight("span_cost_per_fret", &h.span_cost_per_fret);
  w[kUnison] = weight("unison_cost", &h.unison_cost);
  w[kShiftFixed] = weight("shift_cost_fixed", &h.shift_cost_fixed, true, false);
  w[kShiftPerCm] = weight("shift_cost_per_cm", &h.shift_cost_per_cm);
  static const char* shifts[kShiftBands] = {"1", "2", "3_4", "5_7", "8_up"};
  for (int b = 0; b < kShiftBands; ++b)
    w[static_cast<std::size_t>(kShiftBand + b)] =
        weight(std::string("shift") + shifts[b] + "_cost", &h.shift_distance_cost[static_cast<std::size_t>(b)], true,
               true, "shift_distance_cost");
  w[kQuickShift] = weight("quick_shift_cost", &h.quick_shift_cost);
  w[kTopStringChange] = weight("top_string_change_cost", &h.top_string_change_cost);
  for (int k = 0; k < kReachScales; ++k)
    w[static_cast<std::size_t>(kPhraseReach + k)] =
        weight("phrase" + std::to_string(kReachEvents[static_cast<std::size_t>(k)]) + "_stretch_reach_cost",
               &h.phrase_reach_cost[static_cast<std::size_t>(k)], true, true, "phrase_reach_cost");
  w[kTooFast] = weight("too_fast_cost", &h.too_fast_cost, true, false);
  w[kTooFastPerS] = weight("too_fast_cost_per_s", &h.too_fast_cost_per_s, true, false);
  w[kCutSustain] = weight("cut_sustain_cost", &h.cut_sustain_cost);
  w[kFingerMove] = weight("finger_move_cost", &h.finger_move_cost);
  w[kFingerSlide] = weight("finger_slide_cost", &h.finger_slide_cost);
  w[kFingerCross] = weight("finger_cross_cost", &h.finger_cross_cost);
  return w;
}

void set_hand_set_weights(HandModel& h) {
  for (Weight& w : model_weights(h)) *w.value = 0.0;
  const double alpha[kFingers] = {0.8, 0.9, 1.1, 1.3}, beta[kFingers] = {1.2, 1.1, 0.9, 1.0};
  for (std::size_t i = 0; i < kFingers; ++i) h.finger[i].alpha = alpha[i], h.finger[i].beta = beta[i];
  h.press_cost = 0.1;
  h.barre_cost = 0.5;
  h.barre_per_string = 0.15;
  h.height_cost_per_cm = 0.035;
  h.open_in_position_cost = 1.0;
  h.unison_cost = 20.0;
  h.shift_cost_fixed = 0.4;
  h.shift_cost_per_cm = 0.1;
  h.too_fast_cost = 1.0;
  h.too_fast_cost_per_s = 20.0;
  h.cut_sustain_cost = 3.0;
  h.finger_move_cost = 0.1;
}

void add_option_features(const CostModel& m, const Option& o, double* phi) {
  const Voicing& v = o.v;
  const int c = o.c;
  phi[kHeight] += m.hand_y_mm(c) / 10.0;
  phi[kBand + position_band(c)] += 1.0;
  if (v.fretted >= 2) phi[kSpan] += v.fmax - v.fmin;
  phi[kUnison] += strings_in(v.unison_copies);
  // The barre: the index across the strings of the stopped notes at the lowest fret (finger 1).
  int top = kStrings + 1, bottom = 0;
  for (int k = 0; k < v.n; ++k) {
    const auto ks = static_cast<std::size_t>(k);
    if (v.unison_copies & (1u << k)) continue;
    const int s = v.string[ks], f = v.fret[ks], finger = o.fing.finger[ks];
    phi[kString + s - 1] += 1.0;
    phi[kStringBand + CostModel::string_band(s, c)] += 1.0;
    if (f == 0) {
      phi[kOpen] += 1.0;
      if (c >= 5) phi[kOpenInPosition] += 1.0;
    } else if (o.fing.barre && finger == 1) {
      top = std::min(top, s);
      bottom = std::max(bottom, s);
    } else if (finger >= 1 && finger <= kFingers) {
      add_finger(m, finger, c, s, f, phi);
    }
  }
  if (o.fing.barre && bottom > 0) {
    phi[kBarre] += 1.0;
    phi[kBarrePerString] += bottom - top + 1;
    add_finger(m, 1, c, bottom, v.fmin, phi);
  }
}

void add_event_features(const EventTable& t, std::size_t e, const Option& o, double* phi) {
  const std::size_t at =
      (e * static_cast<std::size_t>(EventTable::reach_keys(t.positions)) + static_cast<std::size_t>(t.reach_key(o))) *
      kReachScales;
  for (int k = 0; k < kReachScales; ++k) phi[kPhraseReach + k] += t.unreached[at + static_cast<std::size_t>(k)];
}

void add_transition_features(const CostModel& m, const Option& a, unsigned a_rings, const Option& b, double gap_s,
                             double* phi) {
  const HandModel& h = m.hand();
  if (a.c > 0 && a.c != b.c) {
    phi[kShiftFixed] += 1.0;
    phi[kShiftPerCm] += std::abs(m.hand_y_mm(b.c) - m.hand_y_mm(a.c)) / 10.0;
    phi[kShiftBand + shift_band(std::abs(b.c - a.c))] += 1.0;
    if (gap_s < h.quick_shift_gap_s) phi[kQuickShift] += 1.0;
  }
  if (a.v.top_string > 0) phi[kTopStringChange] += std::abs(a.v.top_string - b.v.top_string);
  add_lacking(m.shift_lacking_s(a.c, a.v.blend, b.c, b.v.blend, gap_s), phi);
  phi[kCutSustain] += strings_in(a_rings & b.v.string_mask);
  for (std::size_t i = 0; i < kFingers; ++i)
    if (b.spot[i] >= 0 && a.spot[i] >= 0 && a.spot[i] != b.spot[i]) {
      phi[kFingerMove] += 1.0;
      if ((a.spot[i] >> 5) == (b.spot[i] >> 5)) phi[kFingerSlide] += 1.0;
      if ((a.spot[i] & 31) == (b.spot[i] & 31)) phi[kFingerCross] += 1.0;
      add_lacking(m.finger_lacking_s(a.spot[i], b.spot[i], gap_s), phi);
    }
}

}  // namespace gtr::fingering::detail
