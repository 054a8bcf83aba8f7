// Private: the cost model as a dot product of weights (HandModel fields) and features of what is
// played, for fitting the weights to human tabs (fit.cpp). Every option's static cost and every
// transition_cost below the impossible (L) is exactly dot(weights, features); a test holds them to it.
#pragma once

#include <string>
#include <vector>

#include "cost_model.h"

namespace gtr::fingering::detail {

// One weight of the model: its name (as set_parameter takes it), where it lives in a HandModel,
// whether a fit must keep it >= 0 (a price that only hinders), and whether a fit moves it at all
// (the hands' speed limits stay what the motion can do).
struct Weight {
  std::string name;
  double* value = nullptr;
  bool non_negative = true;
  bool fitted = true;
  std::string group;  // for the generated header: the HandModel array it belongs to ("" = a field of its own)
};

// Every weight of `hand`, in feature order; the same order and size for every HandModel.
std::vector<Weight> model_weights(HandModel& hand);
std::size_t model_weight_count();

// The weights as they were set by hand before any fit (the design's model; new terms 0): where a
// fit starts, so that refitting the same data gives the same defaults.
void set_hand_set_weights(HandModel& hand);

// Adds the features of option `o` (voicing, position, resolved fingers) to phi[0 .. count).
void add_option_features(const CostModel& model, const Option& o, double* phi);
// Adds the features of EventTable::reach_cost(e, o).
void add_event_features(const EventTable& table, std::size_t e, const Option& o, double* phi);
// Adds the features of transition_cost(model, a, a_rings, b, gap_s).
void add_transition_features(const CostModel& model, const Option& a, unsigned a_rings, const Option& b, double gap_s,
                             double* phi);

}  // namespace gtr::fingering::detail
