#include "gtr/compare/metrics.h"

#include <algorithm>
#include <cmath>
#include <functional>

namespace gtr::compare {

namespace {

// mir_eval rounds distances before comparing so that a note exactly at the tolerance matches.
bool within(double distance, double tolerance) { return distance <= tolerance + 1e-9; }

}  // namespace

std::vector<std::pair<std::size_t, std::size_t>> match_notes(const std::vector<TimedPitch>& ref,
                                                             const std::vector<TimedPitch>& est,
                                                             const MatchOptions& o) {
  // Candidate edges: estimated notes sorted by onset, so each reference note scans a window.
  std::vector<std::size_t> order(est.size());
  for (std::size_t i = 0; i < est.size(); ++i) order[i] = i;
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return est[a].onset_s < est[b].onset_s; });
  std::vector<double> onsets(order.size());
  for (std::size_t i = 0; i < order.size(); ++i) onsets[i] = est[order[i]].onset_s;

  std::vector<std::vector<std::size_t>> edges(ref.size());
  for (std::size_t r = 0; r < ref.size(); ++r) {
    const auto first = std::lower_bound(onsets.begin(), onsets.end(), ref[r].onset_s - o.onset_tolerance_s - 1e-6);
    for (auto it = first; it != onsets.end() && *it <= ref[r].onset_s + o.onset_tolerance_s + 1e-6; ++it) {
      const std::size_t e = order[static_cast<std::size_t>(it - onsets.begin())];
      if (!within(std::abs(est[e].onset_s - ref[r].onset_s), o.onset_tolerance_s)) continue;
      if (!within(std::abs(100.0 * (est[e].pitch - ref[r].pitch)), o.pitch_tolerance_cents)) continue;
      if (o.use_offsets) {
        const double tol = std::max(o.offset_min_tolerance_s, o.offset_ratio * (ref[r].offset_s - ref[r].onset_s));
        if (!within(std::abs(est[e].offset_s - ref[r].offset_s), tol)) continue;
      }
      edges[r].push_back(e);
    }
  }

  // Maximum bipartite matching by augmenting paths (Kuhn); the graphs here are sparse.
  std::vector<long> match_of_est(est.size(), -1);
  std::vector<char> seen(est.size(), 0);
  std::vector<std::size_t> touched;
  std::function<bool(std::size_t)> augment = [&](std::size_t r) {
    for (std::size_t e : edges[r]) {
      if (seen[e]) continue;
      seen[e] = 1;
      touched.push_back(e);
      if (match_of_est[e] < 0 || augment(static_cast<std::size_t>(match_of_est[e]))) {
        match_of_est[e] = static_cast<long>(r);
        return true;
      }
    }
    return false;
  };
  for (std::size_t r = 0; r < ref.size(); ++r) {
    if (edges[r].empty()) continue;
    augment(r);
    for (std::size_t e : touched) seen[e] = 0;
    touched.clear();
  }
  std::vector<std::pair<std::size_t, std::size_t>> pairs;
  for (std::size_t e = 0; e < est.size(); ++e)
    if (match_of_est[e] >= 0) pairs.push_back({static_cast<std::size_t>(match_of_est[e]), e});
  std::sort(pairs.begin(), pairs.end());
  return pairs;
}

Scores make_scores(std::size_t matched, std::size_t reference_notes, std::size_t estimated_notes) {
  Scores s;
  s.matched = matched;
  s.reference_notes = reference_notes;
  s.estimated_notes = estimated_notes;
  s.precision = estimated_notes ? static_cast<double>(matched) / static_cast<double>(estimated_notes) : 0.0;
  s.recall = reference_notes ? static_cast<double>(matched) / static_cast<double>(reference_notes) : 0.0;
  s.f1 = (s.precision + s.recall) > 0 ? 2.0 * s.precision * s.recall / (s.precision + s.recall) : 0.0;
  return s;
}

}  // namespace gtr::compare
