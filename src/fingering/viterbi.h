// Private: the global mode's dynamic programme over an event table, with a per-option price
// adjustment (the fit's loss-augmented and truth-constrained searches use the same search).
#pragma once

#include <algorithm>
#include <limits>
#include <vector>

#include "cost_model.h"

namespace gtr::fingering::detail {

// The option index per event of the cheapest path: sum of Option::cost + adjust(e, j) and of
// transition_cost between consecutive events. `adjust(e, j)` prices option j of event e extra
// (+infinity forbids it). Empty for an empty table.
template <class Adjust>
std::vector<int> cheapest_path(const EventTable& table, const CostModel& model, Adjust&& adjust) {
  const std::size_t E = table.events.size();
  std::vector<int> path(E, -1);
  if (E == 0) return path;
  constexpr double inf = std::numeric_limits<double>::infinity();
  std::vector<std::vector<double>> acc(E);
  std::vector<std::vector<int>> from(E);
  acc[0].resize(table.options(0).size());
  from[0].assign(table.options(0).size(), -1);
  for (std::size_t j = 0; j < table.options(0).size(); ++j) acc[0][j] = table.options(0)[j].cost + adjust(std::size_t{0}, j);
  std::vector<unsigned> prev_rings;
  for (std::size_t e = 1; e < E; ++e) {
    const auto& prev = table.options(e - 1);
    const auto& cur = table.options(e);
    prev_rings.resize(prev.size());
    for (std::size_t i = 0; i < prev.size(); ++i) prev_rings[i] = table.rings_mask(e - 1, prev[i]);
    acc[e].assign(cur.size(), inf);
    from[e].assign(cur.size(), -1);
    const double gap_s = table.onset_s[e] - table.onset_s[e - 1];
    for (std::size_t j = 0; j < cur.size(); ++j) {
      const double extra = adjust(e, j);
      if (extra == inf) continue;
      double best = inf;
      int arg = -1;
      for (std::size_t i = 0; i < prev.size(); ++i) {
        if (acc[e - 1][i] == inf) continue;
        const double v = acc[e - 1][i] + transition_cost(model, prev[i], prev_rings[i], cur[j], gap_s);
        if (v < best) best = v, arg = static_cast<int>(i);
      }
      acc[e][j] = best + cur[j].cost + extra;
      from[e][j] = arg;
    }
  }
  int j = static_cast<int>(std::min_element(acc[E - 1].begin(), acc[E - 1].end()) - acc[E - 1].begin());
  for (std::size_t e = E; e-- > 0;) {
    path[e] = j;
    j = from[e][static_cast<std::size_t>(j)];
  }
  return path;
}

}  // namespace gtr::fingering::detail
