// Window and global modes, skill presets. See gtr/fingering/handrix.h for the model.
#include "gtr/fingering/handrix.h"

#include <algorithm>
#include <limits>

#include "cost_model.h"
#include "finger_pass.h"
#include "gtr/core/error.h"
#include "linear_model.h"
#include "right_hand.h"
#include "viterbi.h"

namespace gtr::fingering {

using detail::CostModel;
using detail::EventTable;
using detail::Option;

Skill parse_skill(std::string_view text) {
  if (text == "novice") return Skill::kNovice;
  if (text == "intermediate") return Skill::kIntermediate;
  if (text == "expert") return Skill::kExpert;
  throw InputError("skill: '" + std::string(text) + "' is not one of novice, intermediate, expert");
}

const char* to_string(Skill skill) {
  switch (skill) {
    case Skill::kNovice:
      return "novice";
    case Skill::kIntermediate:
      return "intermediate";
    case Skill::kExpert:
      return "expert";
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
    case Skill::kIntermediate:
      break;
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
  if (name == "finger_pass") {  // 0 turns the finger pass off
    o.finger_pass.enabled = value != 0.0;
    return;
  }
  if (name == "finger_pass_in_rehearsal") {
    o.finger_pass.in_rehearsal = value != 0.0;
    return;
  }
  if (name == "held_shape_s") {
    o.finger_pass.held_shape_s = value;
    return;
  }
  if (name == "window_beam") {
    o.window_beam = static_cast<int>(value);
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
  if (o.window_beam < 1) throw InputError("HandrixOptions::window_beam: must be at least 1");
}

}  // namespace

namespace {

// The plan that plays option path[e] at every event e of the table.
Plan plan_of_path(Method method, const Score& score, const EventTable& table, const CostModel& model,
                  const std::vector<int>& path, const HandrixOptions& options) {
  Plan plan;
  plan.method = method;
  plan.notes.resize(score.notes.size());
  for (std::size_t e = 0; e < path.size(); ++e) {
    const Option& o = table.options(e)[static_cast<std::size_t>(path[e])];
    const Option* a = e > 0 ? &table.options(e - 1)[static_cast<std::size_t>(path[e - 1])] : nullptr;
    const double trans =
        a ? detail::transition_cost(model, *a, table.rings_mask(e - 1, *a), o, table.onset_s[e] - table.onset_s[e - 1])
          : 0.0;
    detail::commit(plan, table, e, o, trans);
    detail::warn_if_impossible(plan, score, table, e, o, options.hand);
  }
  detail::assign_fingers(score, plan, table.events, model, options);
  detail::assign_right_hand(score, plan, table.events);
  return plan;
}

}  // namespace

Plan plan_window(const Score& score, const Fretboard& board, const HandrixOptions& options) {
  check(options);
  const CostModel model(board, options.hand);
  const EventTable table = detail::build_event_table(score, model, options.chord_tolerance_s, options.avoid);
  const std::vector<int> path = detail::fixed_lag_path(table, model, static_cast<std::size_t>(options.lookahead),
                                                       static_cast<std::size_t>(options.window_beam));
  return plan_of_path(Method::kWindow, score, table, model, path, options);
}

void finger_given(const Score& score, const Fretboard& board, Plan& plan, const HandrixOptions& options) {
  check(options);
  const CostModel model(board, options.hand);
  std::vector<std::int8_t> kept(score.notes.size(), 0);
  bool any = false;
  for (std::size_t i = 0; i < score.notes.size(); ++i)
    if (score.notes[i].finger >= 1 && score.notes[i].finger <= detail::kFingers) {
      kept[i] = static_cast<std::int8_t>(score.notes[i].finger);
      any = true;
    }
  const auto events = group_events(score, options.chord_tolerance_s);
  detail::assign_fingers(score, plan, events, model, options, any ? &kept : nullptr);
  detail::assign_right_hand(score, plan, events);
}

Plan plan_global(const Score& score, const Fretboard& board, const HandrixOptions& options) {
  check(options);
  const CostModel model(board, options.hand);
  const EventTable table = detail::build_event_table(score, model, options.chord_tolerance_s, options.avoid);
  const std::vector<int> path = detail::cheapest_path(table, model, [](std::size_t, std::size_t) { return 0.0; });
  return plan_of_path(Method::kGlobal, score, table, model, path, options);
}

}  // namespace gtr::fingering
