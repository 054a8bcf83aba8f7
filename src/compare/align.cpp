// Chroma features and dynamic time warping, to put two recordings of one piece on one timeline.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <map>

#include "gtr/compare/compare.h"

namespace gtr::compare {

namespace {

// Frames of at most `max_frames` 12-bin chroma vectors (log-compressed, unit length), each
// pooling `group` spectrogram frames.
std::vector<std::array<float, 12>> chroma(const Spectrogram& s, std::size_t group) {
  std::vector<std::array<float, 12>> out((s.frames + group - 1) / group);
  for (auto& v : out) v.fill(0.0f);
  for (std::size_t f = 0; f < s.frames; ++f) {
    auto& v = out[f / group];
    for (int band = 36 - kLowestBand; band <= 108 - kLowestBand; ++band) {
      const float amp = std::pow(10.0f, s.at(f, band) / 20.0f);
      v[static_cast<std::size_t>((band + kLowestBand) % 12)] += amp;
    }
  }
  for (auto& v : out) {
    float norm = 0.0f;
    for (float& x : v) {
      x = std::log1p(100.0f * x);
      norm += x * x;
    }
    norm = std::sqrt(norm);
    for (float& x : v) x = norm > 1e-6f ? x / norm : 1.0f / std::sqrt(12.0f);  // silence: flat
  }
  return out;
}

}  // namespace

namespace {

// The first and one past the last pooled frame whose loudest band is within kActive_dB of the
// recording's loudest: silence (or a faint hum) before and after the music is left out.
std::pair<std::size_t, std::size_t> active_frames(const Spectrogram& s, std::size_t group) {
  constexpr float kActive_dB = 50.0f;
  float peak = -1e30f;
  for (float v : s.db) peak = std::max(peak, v);
  std::size_t first = s.frames, last = 0;
  for (std::size_t f = 0; f < s.frames; ++f) {
    float loudest = -1e30f;
    for (int b = 0; b < kBands; ++b) loudest = std::max(loudest, s.at(f, b));
    if (loudest >= peak - kActive_dB) {
      first = std::min(first, f);
      last = f;
    }
  }
  if (first == s.frames) return {0, (s.frames + group - 1) / group};
  return {first / group, last / group + 1};
}

}  // namespace

std::vector<std::pair<double, double>> align_by_chroma(const Spectrogram& audio, const Spectrogram& reference) {
  if (audio.frames == 0 || reference.frames == 0) return {};
  // Keep the cost matrix within a few tens of megabytes: pool frames for long pieces.
  constexpr std::size_t kMaxFrames = 5000;
  const std::size_t longest = std::max(audio.frames, reference.frames);
  const std::size_t group = std::max<std::size_t>(2, (longest + kMaxFrames - 1) / kMaxFrames);
  const auto ca_all = chroma(audio, group), cr_all = chroma(reference, group);
  // The path runs between the first and last frames of music on each side: one recording's
  // longer silence before or after it (an appended pause, a hum, a recording left running) would
  // otherwise be forced onto the other's first or last notes, bending the path over seconds.
  // Outside, map_time carries the path on at slope 1.
  const auto [a0, a1] = active_frames(audio, group);
  const auto [r0, r1] = active_frames(reference, group);
  const std::vector<std::array<float, 12>> ca(ca_all.begin() + static_cast<long>(a0),
                                              ca_all.begin() + static_cast<long>(a1)),
      cr(cr_all.begin() + static_cast<long>(r0), cr_all.begin() + static_cast<long>(r1));
  const std::size_t n = ca.size(), m = cr.size();
  // Accumulated cost, two rows at a time; the steps taken, one byte per cell (0 diag, 1 from
  // the previous audio frame, 2 from the previous reference frame).
  std::vector<std::uint8_t> step(n * m);
  std::vector<double> prev(m), cur(m);
  constexpr double kSidePenalty = 0.05;  // prefer the diagonal where costs tie
  auto cost = [&](std::size_t i, std::size_t j) {
    double dot = 0.0;
    for (std::size_t k = 0; k < 12; ++k) dot += static_cast<double>(ca[i][k]) * cr[j][k];
    return 1.0 - dot;
  };
  const double inf = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = 0; j < m; ++j) {
      const double c = cost(i, j);
      if (i == 0 && j == 0) {
        cur[j] = c;
        step[0] = 0;
        continue;
      }
      const double diag = (i > 0 && j > 0) ? prev[j - 1] : inf;
      const double up = i > 0 ? prev[j] + kSidePenalty : inf;
      const double left = j > 0 ? cur[j - 1] + kSidePenalty : inf;
      std::uint8_t s = 0;
      double best = diag;
      if (up < best) best = up, s = 1;
      if (left < best) best = left, s = 2;
      cur[j] = best + c;
      step[i * m + j] = s;
    }
    std::swap(prev, cur);
  }
  std::vector<std::pair<double, double>> path;
  std::size_t i = n - 1, j = m - 1;
  const double ha = audio.hop_s * static_cast<double>(group), hr = reference.hop_s * static_cast<double>(group);
  // Frame k pools spectrogram frames [k*group, (k+1)*group): its centre time.
  const double centre = 0.5 * static_cast<double>(group - 1);
  while (true) {
    path.push_back({(static_cast<double>(i + a0) + centre / static_cast<double>(group)) * ha,
                    (static_cast<double>(j + r0) + centre / static_cast<double>(group)) * hr});
    if (i == 0 && j == 0) break;
    const std::uint8_t s = step[i * m + j];
    if (s == 0)
      --i, --j;
    else if (s == 1)
      --i;
    else
      --j;
  }
  std::reverse(path.begin(), path.end());
  return path;
}

namespace {

// The path moved onto anchors (reference s, offset of the audio onset from where the path puts
// it): anchors whose offset disagrees with their neighbours' (median of 9) by more than 25 ms are
// dropped (a wrong onset taken), the path's points are shifted by the interpolated offset, the
// anchors themselves added, and the result kept non-decreasing.
std::vector<std::pair<double, double>> move_onto_anchors(const std::vector<std::pair<double, double>>& path,
                                                         const std::vector<std::pair<double, double>>& inverse,
                                                         const std::vector<std::pair<double, double>>& anchors) {
  std::vector<std::pair<double, double>> kept;
  for (std::size_t i = 0; i < anchors.size(); ++i) {
    const std::size_t lo = i >= 4 ? i - 4 : 0, hi = std::min(anchors.size(), i + 5);
    std::vector<double> v;
    for (std::size_t j = lo; j < hi; ++j) v.push_back(anchors[j].second);
    std::nth_element(v.begin(), v.begin() + static_cast<long>(v.size() / 2), v.end());
    if (std::abs(anchors[i].second - v[v.size() / 2]) <= 0.025) kept.push_back(anchors[i]);
  }
  if (kept.empty()) return path;
  auto offset_at = [&](double r) {
    if (r <= kept.front().first) return kept.front().second;
    if (r >= kept.back().first) return kept.back().second;
    const auto it = std::lower_bound(kept.begin(), kept.end(), r,
                                     [](const std::pair<double, double>& p, double t) { return p.first < t; });
    const auto& b = *it;
    const auto& a = *(it - 1);
    return a.second + (r - a.first) / (b.first - a.first) * (b.second - a.second);
  };
  std::vector<std::pair<double, double>> points;
  for (const auto& [a, r] : path) points.push_back({a + offset_at(r), r});
  for (const auto& [r, off] : kept) points.push_back({map_time(inverse, r) + off, r});
  std::sort(points.begin(), points.end(), [](const std::pair<double, double>& x, const std::pair<double, double>& y) {
    return x.second != y.second ? x.second < y.second : x.first < y.first;
  });
  std::vector<std::pair<double, double>> out;
  for (const auto& p : points)
    if (out.empty() || (p.first >= out.back().first && p.second >= out.back().second)) out.push_back(p);
  return out;
}

std::vector<std::pair<double, double>> inverse_of(const std::vector<std::pair<double, double>>& path) {
  std::vector<std::pair<double, double>> inverse;  // (reference s, audio s)
  for (const auto& [a, r] : path) inverse.push_back({r, a});
  return inverse;
}

}  // namespace

std::vector<std::pair<double, double>> refine_alignment(const std::vector<std::pair<double, double>>& path,
                                                        const std::vector<double>& audio_onsets,
                                                        std::vector<double> reference_onsets, double search_s) {
  if (path.empty() || audio_onsets.empty() || reference_onsets.empty()) return path;
  std::sort(reference_onsets.begin(), reference_onsets.end());
  reference_onsets.erase(std::unique(reference_onsets.begin(), reference_onsets.end()), reference_onsets.end());
  const auto inverse = inverse_of(path);
  // Anchors: (reference s, offset of the nearest audio onset from the path's audio time).
  std::vector<std::pair<double, double>> anchors;
  for (double r : reference_onsets) {
    const double a0 = map_time(inverse, r);
    const auto it = std::lower_bound(audio_onsets.begin(), audio_onsets.end(), a0 - search_s);
    double best = search_s + 1.0;
    for (auto k = it; k != audio_onsets.end() && *k <= a0 + search_s; ++k)
      if (std::abs(*k - a0) < std::abs(best)) best = *k - a0;
    if (std::abs(best) <= search_s) anchors.push_back({r, best});
  }
  return move_onto_anchors(path, inverse, anchors);
}

std::vector<std::pair<double, double>> refine_alignment_by_notes(const std::vector<std::pair<double, double>>& path,
                                                                 const std::vector<TimedPitch>& audio_notes,
                                                                 std::vector<TimedPitch> reference_notes,
                                                                 double search_s) {
  if (path.empty() || audio_notes.empty() || reference_notes.empty()) return path;
  constexpr double kAgree_s = 0.025;     // offsets this close count as one
  constexpr double kNeighbours_s = 1.5;  // the stretch of reference notes that votes on an offset
  std::sort(reference_notes.begin(), reference_notes.end(),
            [](const TimedPitch& x, const TimedPitch& y) { return x.onset_s < y.onset_s; });
  // The audio's onsets by pitch, sorted.
  std::map<long, std::vector<double>> by_pitch;
  for (const TimedPitch& n : audio_notes) by_pitch[std::lround(n.pitch)].push_back(n.onset_s);
  for (auto& [p, v] : by_pitch) std::sort(v.begin(), v.end());
  const auto inverse = inverse_of(path);
  // Each reference note's candidates: offsets from the path of the audio's onsets of its pitch
  // within `search_s`. A chroma path can sit a few hundred ms off for seconds (a sustained
  // passage whose two timbres decay differently), further than the spacing of the notes, so the
  // nearest onset of any pitch would be a neighbour's; of the same pitch it rarely is.
  const std::size_t n = reference_notes.size();
  std::vector<std::vector<double>> cands(n);
  for (std::size_t k = 0; k < n; ++k) {
    const auto it = by_pitch.find(std::lround(reference_notes[k].pitch));
    if (it == by_pitch.end()) continue;
    const double a0 = map_time(inverse, reference_notes[k].onset_s);
    for (auto a = std::lower_bound(it->second.begin(), it->second.end(), a0 - search_s);
         a != it->second.end() && *a <= a0 + search_s; ++a)
      cands[k].push_back(*a - a0);
  }
  // The offset of a stretch is the one most of its notes agree on (ties: the smaller shift); each
  // note's candidate nearest to it, within kAgree_s, is an anchor.
  std::vector<std::pair<double, double>> anchors;
  std::size_t lo = 0, hi = 0;
  for (std::size_t k = 0; k < n; ++k) {
    if (cands[k].empty()) continue;
    const double r = reference_notes[k].onset_s;
    while (reference_notes[lo].onset_s < r - kNeighbours_s) ++lo;
    while (hi < n && reference_notes[hi].onset_s <= r + kNeighbours_s) ++hi;
    double best = 0.0;
    int best_votes = -1;
    for (std::size_t j = lo; j < hi; ++j)
      for (double d : cands[j]) {
        int votes = 0;
        for (std::size_t i = lo; i < hi; ++i)
          votes += std::any_of(cands[i].begin(), cands[i].end(), [&](double c) { return std::abs(c - d) <= kAgree_s; });
        if (votes > best_votes || (votes == best_votes && std::abs(d) < std::abs(best))) best = d, best_votes = votes;
      }
    double nearest = search_s + 1.0;
    for (double c : cands[k])
      if (std::abs(c - best) < std::abs(nearest - best)) nearest = c;
    if (std::abs(nearest - best) <= kAgree_s && (anchors.empty() || anchors.back().first != r))
      anchors.push_back({r, nearest});
  }
  return move_onto_anchors(path, inverse, anchors);
}

double map_time(const std::vector<std::pair<double, double>>& path, double audio_s) {
  if (path.empty()) return audio_s;
  // Collapse runs of one audio time into their mean reference time, then interpolate.
  std::vector<std::pair<double, double>> pts;
  for (std::size_t k = 0; k < path.size();) {
    std::size_t e = k;
    double sum = 0.0;
    while (e < path.size() && path[e].first == path[k].first) sum += path[e++].second;
    pts.push_back({path[k].first, sum / static_cast<double>(e - k)});
    k = e;
  }
  if (audio_s <= pts.front().first) return pts.front().second + (audio_s - pts.front().first);
  if (audio_s >= pts.back().first) return pts.back().second + (audio_s - pts.back().first);
  const auto it = std::lower_bound(pts.begin(), pts.end(), audio_s,
                                   [](const std::pair<double, double>& p, double t) { return p.first < t; });
  const auto& b = *it;
  const auto& a = *(it - 1);
  const double f = (audio_s - a.first) / (b.first - a.first);
  return a.second + f * (b.second - a.second);
}

}  // namespace gtr::compare
