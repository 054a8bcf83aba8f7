// Private: the searches over an event table: the global mode's dynamic programme (with a per-option
// price adjustment, for the fit's loss-augmented and truth-constrained searches) and the window
// mode's fixed-lag version of it.
#pragma once

#include <algorithm>
#include <cstdint>
#include <limits>
#include <vector>

#include "cost_model.h"

namespace gtr::fingering::detail {

// One step of the forward pass: acc_cur[j] = the cheapest cost of reaching option j of event e
// (from[j]: its predecessor) from the costs acc_prev of event e - 1's options, plus the option's
// own cost and extra(j) (an adjustment; infinity = forbidden). With non-negative transitions a
// step costs at least the hand's shift, so the predecessors are read cheapest first, the reading
// stops once one alone costs more than the best so far, and one whose shift alone takes it past
// the best is passed over: the same result (ties to the lowest index) as reading them all.
class ForwardStep {
 public:
  // `beam`: read at most this many predecessors, the cheapest (an approximation unless unbounded).
  explicit ForwardStep(std::size_t beam = std::numeric_limits<std::size_t>::max()) : beam_(beam) {}
  template <class Extra>
  void operator()(const EventTable& table, const CostModel& model, std::size_t e, const std::vector<double>& acc_prev,
                  Extra&& extra, std::vector<double>& acc_cur, std::vector<int>& from) {
    constexpr double inf = std::numeric_limits<double>::infinity();
    const auto& prev = table.options(e - 1);
    const auto& cur = table.options(e);
    const bool prune = model.transitions_non_negative();
    auto cheaper = [&](std::uint32_t x, std::uint32_t y) {
      return acc_prev[x] < acc_prev[y] || (acc_prev[x] == acc_prev[y] && x < y);
    };
    order_.clear();
    if (beam_ < prev.size()) {
      // The beam's few cheapest, kept in order as they come: an insertion each, no heap.
      for (std::uint32_t i = 0; i < prev.size(); ++i) {
        if (!(acc_prev[i] < inf) || (order_.size() == beam_ && !cheaper(i, order_.back()))) continue;
        if (order_.size() == beam_) order_.pop_back();
        auto at = order_.end();
        while (at != order_.begin() && cheaper(i, *(at - 1))) --at;
        order_.insert(at, i);
      }
    } else {
      for (std::uint32_t i = 0; i < prev.size(); ++i)
        if (acc_prev[i] < inf) order_.push_back(i);
      if (prune) std::sort(order_.begin(), order_.end(), cheaper);
    }
    // The kept predecessors, in the order they are read, with what the loop reads of each packed
    // in one record (gathered once per event, not once per option).
    const TransitionView* prev_view = table.views(e - 1);
    preds_.clear();
    for (const std::uint32_t i : order_)
      preds_.push_back(Predecessor{acc_prev[i], prev_view[i], table.rings_mask(e - 1, prev[i]), static_cast<int>(i)});
    acc_cur.assign(cur.size(), inf);
    from.assign(cur.size(), -1);
    const EventGap gap = event_gap(model, table.onset_s[e] - table.onset_s[e - 1]);
    const double* reach = table.reach_costs(e);
    const TransitionView* cur_view = table.views(e);
    for (std::size_t j = 0; j < cur.size(); ++j) {
      const double x = extra(j);
      if (x == inf) continue;
      const TransitionView b = cur_view[j];
      double best = inf;
      int arg = -1;
      for (const Predecessor& p : preds_) {
        if (prune && p.acc > best) break;
        if (prune && p.acc + shift_cost(model, p.view, b) > best) continue;
        const double v = p.acc + transition_cost(model, p.view, p.rings, b, gap);
        if (v < best || (v == best && p.index < arg)) best = v, arg = p.index;
      }
      acc_cur[j] = best + cur[j].cost + table.reach_cost_from(reach, cur[j]) + x;
      from[j] = arg;
    }
  }

 private:
  struct Predecessor {
    double acc;  // acc_prev
    TransitionView view;
    unsigned rings;  // EventTable::rings_mask
    int index;
  };
  std::size_t beam_;
  std::vector<std::uint32_t> order_;
  std::vector<Predecessor> preds_;
};

// The option index per event of the cheapest path: sum of Option::cost + adjust(e, j) and of
// transition_cost between consecutive events. `adjust(e, j)` prices option j of event e extra
// (+infinity forbids it). Empty for an empty table.
template <class Adjust>
std::vector<int> cheapest_path(const EventTable& table, const CostModel& model, Adjust&& adjust) {
  const std::size_t E = table.events.size();
  std::vector<int> path(E, -1);
  if (E == 0) return path;
  std::vector<std::vector<double>> acc(E);
  std::vector<std::vector<int>> from(E);
  acc[0].resize(table.options(0).size());
  from[0].assign(table.options(0).size(), -1);
  for (std::size_t j = 0; j < table.options(0).size(); ++j)
    acc[0][j] = table.options(0)[j].cost + table.reach_cost(0, table.options(0)[j]) + adjust(std::size_t{0}, j);
  ForwardStep step;
  for (std::size_t e = 1; e < E; ++e)
    step(
        table, model, e, acc[e - 1], [&](std::size_t j) { return adjust(e, j); }, acc[e], from[e]);
  int j = static_cast<int>(std::min_element(acc[E - 1].begin(), acc[E - 1].end()) - acc[E - 1].begin());
  for (std::size_t e = E; e-- > 0;) {
    path[e] = j;
    j = from[e][static_cast<std::size_t>(j)];
  }
  return path;
}

// The option index per event chosen with `lag` events of look-ahead (lag >= 1), as a player reading
// ahead would: the forward costs of cheapest_path run to event T + lag, and T takes the option on the
// cheapest path to there that continues the choice already made at T - 1 (so the plan is a path
// whose every step was priced). Forward rows are kept for the last lag + 2 events only: memory
// stays flat in the piece's length. `beam`: ForwardStep's.
inline std::vector<int> fixed_lag_path(const EventTable& table, const CostModel& model, std::size_t lag,
                                       std::size_t beam) {
  const std::size_t E = table.events.size();
  std::vector<int> path(E, -1);
  if (E == 0) return path;
  constexpr double inf = std::numeric_limits<double>::infinity();
  const std::size_t R = lag + 2;
  std::vector<std::vector<double>> acc(R);
  std::vector<std::vector<int>> from(R);
  auto trace = [&](std::size_t k, std::size_t T, std::size_t end) {
    int a = static_cast<int>(k);
    for (std::size_t e = end; e > T && a >= 0; --e) a = from[e % R][static_cast<std::size_t>(a)];
    return a;
  };
  // Commits event T with the forward costs known up to `end`: the option at T of the cheapest path
  // to `end`, when that path passes through path[T - 1] (the common case). Else the option at T
  // that is cheapest after path[T - 1]: the step from it, plus the cheapest kept path from the
  // option on to `end`.
  std::vector<double> ahead;
  auto commit = [&](std::size_t T, std::size_t end) {
    const auto& last = acc[end % R];
    const auto best = static_cast<std::size_t>(std::min_element(last.begin(), last.end()) - last.begin());
    const int a = trace(best, T, end);
    if (T == 0 || (a >= 0 && from[T % R][static_cast<std::size_t>(a)] == path[T - 1])) {
      path[T] = a >= 0 ? a : static_cast<int>(best);
      return;
    }
    const auto& at = acc[T % R];
    const auto& opts = table.options(T);
    ahead.assign(opts.size(), inf);
    for (std::size_t k = 0; k < last.size(); ++k) {
      const int t = last[k] == inf ? -1 : trace(k, T, end);
      if (t >= 0)
        ahead[static_cast<std::size_t>(t)] =
            std::min(ahead[static_cast<std::size_t>(t)], last[k] - at[static_cast<std::size_t>(t)]);
    }
    const Option& p = table.options(T - 1)[static_cast<std::size_t>(path[T - 1])];
    const TransitionView& p_view = table.views(T - 1)[static_cast<std::size_t>(path[T - 1])];
    const TransitionView* view = table.views(T);
    const unsigned rings = table.rings_mask(T - 1, p);
    const EventGap gap = event_gap(model, table.onset_s[T] - table.onset_s[T - 1]);
    double cheapest = inf;
    int pick = 0;
    for (std::size_t j = 0; j < opts.size(); ++j) {
      if (ahead[j] == inf) continue;
      const double v =
          transition_cost(model, p_view, rings, view[j], gap) + opts[j].cost + table.reach_cost(T, opts[j]) + ahead[j];
      if (v < cheapest) cheapest = v, pick = static_cast<int>(j);
    }
    path[T] = pick;
  };
  ForwardStep step(beam);
  for (std::size_t e = 0; e < E; ++e) {
    const auto& cur = table.options(e);
    if (e == 0) {
      acc[0].resize(cur.size());
      from[0].assign(cur.size(), -1);
      for (std::size_t j = 0; j < cur.size(); ++j) acc[0][j] = cur[j].cost + table.reach_cost(0, cur[j]);
    } else {
      step(
          table, model, e, acc[(e - 1) % R], [](std::size_t) { return 0.0; }, acc[e % R], from[e % R]);
    }
    if (e >= lag) commit(e - lag, e);
  }
  for (std::size_t T = E > lag ? E - lag : 0; T < E; ++T) commit(T, E - 1);
  return path;
}

}  // namespace gtr::fingering::detail
