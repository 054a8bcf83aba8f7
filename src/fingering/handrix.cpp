// Window and global modes, skill presets. See gtr/fingering/handrix.h for the model.
#include "gtr/fingering/handrix.h"

#include <algorithm>
#include <limits>

#include "cost_model.h"
#include "linear_model.h"
#include "viterbi.h"
#include "gtr/core/error.h"

namespace gtr::fingering {

using detail::CostModel;
using detail::EventTable;
using detail::HandState;
using detail::Option;

Skill parse_skill(std::string_view text) {
  if (text == "novice") return Skill::kNovice;
  if (text == "intermediate") return Skill::kIntermediate;
  if (text == "expert") return Skill::kExpert;
  throw InputError("skill: '" + std::string(text) + "' is not one of novice, intermediate, expert");
}

const char* to_string(Skill skill) {
  switch (skill) {
    case Skill::kNovice: return "novice";
    case Skill::kIntermediate: return "intermediate";
    case Skill::kExpert: return "expert";
  }
  return "?";
}

HandrixOptions HandrixOptions::preset(Skill skill, std::optional<double> hand_size_mm) {
  HandrixOptions o;  // the defaults are the intermediate player
  HandModel& h = o.hand;
  switch (skill) {
    case Skill::kNovice:
      o.lookahead = 3;
      h.span_fraction = 0.52;
      h.height_cost_per_cm *= 4.0;  // stays near the nut
      h.shift_cost_fixed *= 2.0;
      h.shift_cost_per_cm *= 2.0;
      h.barre_cost *= 2.5;
      h.open_in_position_cost = 0.0;
      break;
    case Skill::kIntermediate: break;
    case Skill::kExpert:
      o.lookahead = 12;
      h.span_fraction = 0.68;
      h.height_cost_per_cm *= 0.3;
      h.shift_cost_fixed *= 0.6;
      h.shift_cost_per_cm *= 0.6;
      h.barre_cost *= 0.6;
      break;
  }
  if (hand_size_mm) {
    if (!(*hand_size_mm >= 120.0 && *hand_size_mm <= 260.0))
      throw InputError("hand_size_mm: " + std::to_string(*hand_size_mm) + " mm is not a human hand (120..260)");
    h.hand_size_mm = *hand_size_mm;
  }
  return o;
}

void set_parameter(HandrixOptions& o, std::string_view name, double value) {
  HandModel& h = o.hand;
  for (const detail::Weight& w : detail::model_weights(h))
    if (name == w.name) {
      *w.value = value;
      return;
    }
  struct Field {
    const char* name;
    double* field;
  };
  const Field fields[] = {{"hand_size_mm", &h.hand_size_mm},
                          {"span_fraction", &h.span_fraction},
                          {"shift_speed_mm_s", &h.limits.hand_speed_mm_s},
                          {"shift_accel_mm_s2", &h.limits.hand_accel_mm_s2},
                          {"min_shift_s", &h.limits.min_shift_s},
                          {"wrist_turn_s", &h.wrist_turn_s},
                          {"shift_lost_s", &h.shift_lost_s},
                          {"rehearsal_too_fast_cost", &h.rehearsal_too_fast_cost},
                          {"rehearsal_too_fast_cost_per_s", &h.rehearsal_too_fast_cost_per_s},
                          {"finger_reuse_s", &h.finger_reuse_s},
                          {"finger_speed_mm_s", &h.finger_speed_mm_s},
                          {"finger_travel_min_s", &h.finger_travel_min_s},
                          {"index_reach_back_frets", &h.index_reach_back_frets},
                          {"finger_curl_frets", &h.finger_curl_frets},
                          {"window_decay", &h.window_decay},
                          {"window_escape_cost", &h.window_escape_cost},
                          {"avoid_cost", &h.avoid_cost},
                          {"quick_shift_gap_s", &h.quick_shift_gap_s},
                          {"chord_tolerance_s", &o.chord_tolerance_s}};
  for (const Field& f : fields)
    if (name == f.name) {
      *f.field = value;
      return;
    }
  if (name == "lookahead") {
    o.lookahead = static_cast<int>(value);
    return;
  }
  // finger1.alpha .. finger4.m
  if (name.size() > 8 && name.substr(0, 6) == "finger" && name[6] >= '1' && name[6] <= '4' && name[7] == '.') {
    FingerParams& p = h.finger[static_cast<std::size_t>(name[6] - '1')];
    const std::string_view what = name.substr(8);
    if (what == "lambda") return void(p.lambda = value);
    if (what == "m") return void(p.m = value);
  }
  throw InputError("unknown parameter '" + std::string(name) + "'");
}

namespace {

void check(const HandrixOptions& o) {
  if (o.lookahead < 1 || o.lookahead > 256) throw InputError("HandrixOptions::lookahead: must be between 1 and 256");
}

}  // namespace

Plan plan_window(const Score& score, const Fretboard& board, const HandrixOptions& options) {
  check(options);
  const CostModel model(board, options.hand);
  const EventTable table = detail::build_event_table(score, model, options.chord_tolerance_s, options.avoid);
  Plan plan;
  plan.method = Method::kWindow;
  plan.notes.resize(score.notes.size());
  const std::size_t E = table.events.size();
  const int C = model.positions();
  const auto W = static_cast<std::size_t>(options.lookahead);
  // A position that cannot play a look-ahead event counts this much for it (rather than L, so the
  // sums stay comparable when every position fails one event).
  const double unplayable = 1e3;
  // Per look-ahead event t and position c: what t costs when c plays it badly and the hand goes
  // to t's best position c*(t) instead: t's best cost, the escape cost, and the shift c -> c*(t) if
  // it cannot be made in the time since the event before t (the cut session's time model, priced
  // as in context_cost; the wrist's turn is left out, the blend being unknown ahead).
  const auto row = static_cast<std::size_t>(C + 1);
  std::vector<double> escape(E * row, unplayable);
  for (std::size_t t = 0; t < E; ++t) {
    double m = std::numeric_limits<double>::infinity();
    int at = 0;
    for (int c = 1; c <= C; ++c)
      if (table.held(t, c) < m) m = table.held(t, c), at = c;
    const double gap = t > 0 ? table.onset_s[t] - table.onset_s[t - 1] : 1e9;
    for (int c = 1; c <= C; ++c)
      escape[t * row + static_cast<std::size_t>(c)] =
          std::min(unplayable, m + options.hand.window_escape_cost + model.too_fast(c, 0.5f, at, 0.5f, gap));
  }
  std::vector<double> weight(W, 1.0);
  for (std::size_t k = 1; k < W; ++k) weight[k] = weight[k - 1] * options.hand.window_decay;
  // Without decay the look-ahead sum is a difference of prefix sums over events, per position:
  // prefix[t * (C + 1) + c] = sum over t' < t of min(held(t', c), escape(t', c)).
  const bool flat = options.hand.window_decay == 1.0;
  std::vector<double> prefix;
  if (flat) {
    prefix.assign((E + 1) * row, 0.0);
    for (std::size_t t = 0; t < E; ++t)
      for (std::size_t c = 1; c < row; ++c)
        prefix[(t + 1) * row + c] = prefix[t * row + c] + std::min(table.held(t, static_cast<int>(c)), escape[t * row + c]);
  }
  HandState hand;
  std::vector<double> chi(static_cast<std::size_t>(C + 1));
  std::vector<int> pick(static_cast<std::size_t>(C + 1));
  for (std::size_t T = 0; T < E; ++T) {
    // Event T itself, with its context (shift from the hand now, fingers moving, cut sustains).
    std::fill(chi.begin(), chi.end(), std::numeric_limits<double>::infinity());
    std::fill(pick.begin(), pick.end(), -1);
    const auto& opts = table.options(T);
    const unsigned ringing = detail::ringing_mask(hand, table.onset_s[T]);
    for (std::size_t j = 0; j < opts.size(); ++j) {
      const Option& o = opts[j];
      const double cost = o.cost + detail::context_cost(model, hand, ringing, o, table.onset_s[T]);
      const auto c = static_cast<std::size_t>(o.c);
      if (cost < chi[c]) chi[c] = cost, pick[c] = static_cast<int>(j);
    }
    // chi(c) = f_wrist(c) + sum over the window of resolveFingers(c, t).
    int best_c = -1;
    double best = std::numeric_limits<double>::infinity();
    for (int c = 1; c <= C; ++c) {
      const auto cs = static_cast<std::size_t>(c);
      if (pick[cs] < 0) continue;
      double sum = chi[cs];
      const std::size_t end = std::min(E, T + W);
      if (flat) {
        if (T + 1 < end) sum += prefix[end * static_cast<std::size_t>(C + 1) + cs] - prefix[(T + 1) * static_cast<std::size_t>(C + 1) + cs];
      } else {
        for (std::size_t t = T + 1; t < end; ++t) sum += weight[t - T] * std::min(table.held(t, c), escape[t * row + cs]);
      }
      if (sum < best) best = sum, best_c = c;
    }
    const Option& o = opts[static_cast<std::size_t>(pick[static_cast<std::size_t>(best_c)])];
    detail::commit(plan, table, T, o, chi[static_cast<std::size_t>(best_c)] - o.cost);
    detail::warn_if_impossible(plan, score, table, T, o, options.hand);
    detail::advance(hand, o, score, table.events[T]);
  }
  assign_right_hand(score, plan, options.chord_tolerance_s);
  return plan;
}

Plan plan_global(const Score& score, const Fretboard& board, const HandrixOptions& options) {
  check(options);
  const CostModel model(board, options.hand);
  const EventTable table = detail::build_event_table(score, model, options.chord_tolerance_s, options.avoid, false);
  Plan plan;
  plan.method = Method::kGlobal;
  plan.notes.resize(score.notes.size());
  const std::size_t E = table.events.size();
  if (E == 0) return plan;
  const std::vector<int> path = detail::cheapest_path(table, model, [](std::size_t, std::size_t) { return 0.0; });
  for (std::size_t e = 0; e < E; ++e) {
    const Option& o = table.options(e)[static_cast<std::size_t>(path[e])];
    const Option* a = e > 0 ? &table.options(e - 1)[static_cast<std::size_t>(path[e - 1])] : nullptr;
    const double trans = a ? detail::transition_cost(model, *a, table.rings_mask(e - 1, *a), o, table.onset_s[e] - table.onset_s[e - 1]) : 0.0;
    detail::commit(plan, table, e, o, trans);
    detail::warn_if_impossible(plan, score, table, e, o, options.hand);
  }
  assign_right_hand(score, plan, options.chord_tolerance_s);
  return plan;
}

}  // namespace gtr::fingering
