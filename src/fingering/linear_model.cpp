#include "linear_model.h"

#include <cmath>
#include <cstdlib>

namespace gtr::fingering::detail {

namespace {

// Feature indices, in model_weights() order.
enum : int {
  kAlpha = 0,                         // finger i's stretch toward the body (4)
  kBeta = kAlpha + kFingers,          // ... toward the nut (4)
  kUse = kBeta + kFingers,            // a note pressed by finger i (4)
  kPress = kUse + kFingers,
  kBarre,
  kBarrePerString,
  kHeight,
  kOpenInPosition,
  kOpen,
  kString,                            // per string (6)
  kBand = kString + kStrings,         // per position band
  kSpan = kBand + kPositionBands,
  kUnison,
  kShiftFixed,
  kShiftPerCm,
  kQuickShift,
  kTopStringChange,
  kTooFast,
  kTooFastPerS,
  kCutSustain,
  kFingerMove,
  kCount
};

void add_finger(const CostModel& m, int finger, int c, int s, int f, double* phi) {
  phi[(m.forward(finger, c, s, f) ? kAlpha : kBeta) + finger - 1] += m.stretch(finger, c, s, f);
  phi[kUse + finger - 1] += 1.0;
  phi[kPress] += 1.0;
}

void add_lacking(double lacking_s, double* phi) {
  if (lacking_s <= 0.0) return;
  phi[kTooFast] += 1.0;
  phi[kTooFastPerS] += lacking_s;
}

}  // namespace

std::size_t model_weight_count() { return kCount; }

std::vector<Weight> model_weights(HandModel& h) {
  std::vector<Weight> w(kCount);
  for (int i = 0; i < kFingers; ++i) {
    const std::string f = "finger" + std::to_string(i + 1) + ".";
    FingerParams& p = h.finger[static_cast<std::size_t>(i)];
    w[static_cast<std::size_t>(kAlpha + i)] = {f + "alpha", &p.alpha};
    w[static_cast<std::size_t>(kBeta + i)] = {f + "beta", &p.beta};
    w[static_cast<std::size_t>(kUse + i)] = {f + "use", &p.use, false};
  }
  w[kPress] = {"press_cost", &h.press_cost};
  w[kBarre] = {"barre_cost", &h.barre_cost};
  w[kBarrePerString] = {"barre_per_string", &h.barre_per_string};
  w[kHeight] = {"height_cost_per_cm", &h.height_cost_per_cm};
  w[kOpenInPosition] = {"open_in_position_cost", &h.open_in_position_cost};
  w[kOpen] = {"open_cost", &h.open_cost, false};
  for (int s = 0; s < kStrings; ++s)
    w[static_cast<std::size_t>(kString + s)] = {"string" + std::to_string(s + 1) + "_cost", &h.string_cost[static_cast<std::size_t>(s)], false};
  static const char* bands[kPositionBands] = {"1", "2_3", "4_5", "6_7", "8_9", "10_12", "13_up"};
  for (int b = 0; b < kPositionBands; ++b)
    w[static_cast<std::size_t>(kBand + b)] = {std::string("position") + bands[b] + "_cost", &h.position_band_cost[static_cast<std::size_t>(b)], false};
  w[kSpan] = {"span_cost_per_fret", &h.span_cost_per_fret};
  w[kUnison] = {"unison_cost", &h.unison_cost};
  w[kShiftFixed] = {"shift_cost_fixed", &h.shift_cost_fixed};
  w[kShiftPerCm] = {"shift_cost_per_cm", &h.shift_cost_per_cm};
  w[kQuickShift] = {"quick_shift_cost", &h.quick_shift_cost};
  w[kTopStringChange] = {"top_string_change_cost", &h.top_string_change_cost};
  w[kTooFast] = {"too_fast_cost", &h.too_fast_cost, true, false};
  w[kTooFastPerS] = {"too_fast_cost_per_s", &h.too_fast_cost_per_s, true, false};
  w[kCutSustain] = {"cut_sustain_cost", &h.cut_sustain_cost};
  w[kFingerMove] = {"finger_move_cost", &h.finger_move_cost};
  return w;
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

void add_transition_features(const CostModel& m, const Option& a, unsigned a_rings, const Option& b, double gap_s,
                             double* phi) {
  const HandModel& h = m.hand();
  if (a.c > 0 && a.c != b.c) {
    phi[kShiftFixed] += 1.0;
    phi[kShiftPerCm] += std::abs(m.hand_y_mm(b.c) - m.hand_y_mm(a.c)) / 10.0;
    if (gap_s < h.quick_shift_gap_s) phi[kQuickShift] += 1.0;
  }
  if (a.v.top_string > 0) phi[kTopStringChange] += std::abs(a.v.top_string - b.v.top_string);
  add_lacking(m.shift_lacking_s(a.c, a.v.blend, b.c, b.v.blend, gap_s), phi);
  phi[kCutSustain] += strings_in(a_rings & b.v.string_mask);
  for (std::size_t i = 0; i < kFingers; ++i)
    if (b.spot[i] >= 0 && a.spot[i] >= 0 && a.spot[i] != b.spot[i]) {
      phi[kFingerMove] += 1.0;
      add_lacking(m.finger_lacking_s(a.spot[i], b.spot[i], gap_s), phi);
    }
}

}  // namespace gtr::fingering::detail
