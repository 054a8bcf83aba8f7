#include "gtr/compare/compare.h"

#include <algorithm>
#include <cmath>
#include <iterator>
#include <limits>
#include <utility>

#include "gtr/compare/basic_pitch.h"

namespace gtr::compare {

namespace {

// How far back a sounding pitch's band is looked at for its level before an onset.
constexpr double kRecent_s = 0.3;
// ... and how long after its onset its attack is over.
constexpr double kAttack_s = 0.1;

struct Event {
  double time_s = 0.0;  // audio time
  bool detected = false;
  PitchActivations act;
  float strongest = 0.0f;
  std::vector<float> rise;
  std::vector<float> level;         // band magnitudes after the onset
  std::vector<float> level_before;  // ... and before it, at the same peaks
};

// The median peak salience of the detected onsets: a typical note's level in this recording.
float typical_salience(const std::vector<Event>& events) {
  std::vector<float> v;
  for (const Event& e : events)
    if (e.detected) v.push_back(peak_salience(e.rise));
  if (v.empty()) return 1e-9f;
  std::nth_element(v.begin(), v.begin() + static_cast<long>(v.size() / 2), v.end());
  return std::max(1e-9f, v[v.size() / 2]);
}

int harmonic_offset(int h) { return static_cast<int>(std::lround(12.0 * std::log2(static_cast<double>(h)))); }

std::size_t pitch_index(int pitch) { return static_cast<std::size_t>(pitch - kLowestPitch); }
bool in_pitch_range(int pitch) { return pitch >= kLowestPitch && pitch <= kHighestPitch; }

// The L1 penalty that keeps decompositions sparse, per pitch, in the rise's units. Expected
// pitches are cheaper: the score says they may be there.
std::vector<float> penalties(const std::vector<float>& rise, const std::vector<int>& expected) {
  const float peak = *std::max_element(rise.begin(), rise.end());
  std::vector<float> pen(kPitches, 1.0f * peak);
  for (int p : expected)
    if (in_pitch_range(p)) pen[pitch_index(p)] = 0.0f;
  return pen;
}

float typical_strength(const std::vector<Event>& events) {
  std::vector<float> v;
  for (const Event& e : events)
    if (e.detected && e.strongest > 0) v.push_back(e.strongest);
  if (v.empty())
    for (const Event& e : events)
      if (e.strongest > 0) v.push_back(e.strongest);
  if (v.empty()) return 1e-9f;
  std::nth_element(v.begin(), v.begin() + static_cast<long>(v.size() / 2), v.end());
  return std::max(1e-9f, v[v.size() / 2]);
}

void finish_event(Event& e) { e.strongest = *std::max_element(e.act.begin(), e.act.end()); }

// Where a found note's band falls 14 dB under its peak in the spectrogram (or `limit_s`).
double estimate_offset(const Spectrogram& s, int pitch, double onset_s, double limit_s) {
  if (s.frames == 0 || pitch < kLowestBand || pitch > kHighestBand) return onset_s + 0.1;
  const int band = pitch - kLowestBand;
  auto frame_of = [&](double t) {
    return std::min(s.frames - 1, static_cast<std::size_t>(std::max(0.0, std::lround(t / s.hop_s) * 1.0)));
  };
  const std::size_t start = frame_of(onset_s), peak_end = frame_of(onset_s + 0.1), end = frame_of(limit_s);
  float peak = -200.0f;
  for (std::size_t f = start; f <= peak_end; ++f) peak = std::max(peak, s.at(f, band));
  for (std::size_t f = peak_end; f <= end; ++f)
    if (s.at(f, band) < peak - 14.0f) return std::max(onset_s + s.hop_s, static_cast<double>(f) * s.hop_s);
  return std::max(onset_s + s.hop_s, limit_s);
}

void set_offsets(std::vector<FoundNote>& notes, const Spectrogram& s, double end_s) {
  // Limit: the next onset of the same pitch.
  std::vector<std::size_t> order(notes.size());
  for (std::size_t i = 0; i < notes.size(); ++i) order[i] = i;
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return notes[a].pitch != notes[b].pitch ? notes[a].pitch < notes[b].pitch : notes[a].onset_s < notes[b].onset_s;
  });
  for (std::size_t k = 0; k < order.size(); ++k) {
    FoundNote& n = notes[order[k]];
    double limit = end_s;
    if (k + 1 < order.size() && notes[order[k + 1]].pitch == n.pitch) limit = notes[order[k + 1]].onset_s;
    n.offset_s = estimate_offset(s, n.pitch, n.onset_s, std::max(limit, n.onset_s + 0.02));
  }
}

// A picture of what the score should sound like: each note's template partials, decaying.
Spectrogram score_spectrogram(const Score& score, double hop_s, double length_s) {
  Spectrogram s;
  s.hop_s = hop_s;
  s.frames = static_cast<std::size_t>(std::ceil(length_s / hop_s)) + 1;
  std::vector<float> lin(s.frames * kBands, 0.0f);
  const auto& w = template_weights();
  const auto& off = template_offsets();
  for (const Note& n : score.notes) {
    const auto first = static_cast<std::size_t>(std::max(0.0, n.onset_s / hop_s));
    const auto last =
        std::min(s.frames - 1, static_cast<std::size_t>((n.onset_s + std::max(n.duration_s, hop_s)) / hop_s));
    const float amp = 0.3f * static_cast<float>(n.velocity) / 127.0f;
    for (std::size_t f = first; f <= last; ++f) {
      const float decay = std::exp(-static_cast<float>(static_cast<double>(f - first) * hop_s) * 1.5f);
      for (std::size_t h = 0; h < w.size(); ++h) {
        const int band = n.pitch + off[h] - kLowestBand;
        if (band < 0 || band >= kBands) continue;
        lin[f * kBands + static_cast<std::size_t>(band)] += amp * decay * static_cast<float>(w[h]);
      }
    }
  }
  s.db.resize(lin.size());
  for (std::size_t i = 0; i < lin.size(); ++i) s.db[i] = 20.0f * std::log10(std::max(lin[i], 1e-6f));
  return s;
}

// The audio's delay against the score, slowly varying: FluidSynth's player applies each tempo
// change at a 64-frame block, so a piece with hundreds of them (rubato written as tempo events)
// drifts from the score by a few tenths of a second over minutes. The score is cut into segments
// of `kSegment_s`; each segment's hits (expected onsets with a detected one within 20 ms) are
// counted at every lag of a 2 ms grid within +-max_lag, and one lag per segment is chosen by
// dynamic programming, a change between neighbouring segments costing hits and limited to
// `kMaxChange_s`: a regular rhythm's other lags (a sixteenth early or late) lie further than that,
// so the curve cannot wander onto them. Each segment's lag is then refined by the median residual
// of its agreeing onsets. Without drift this is one constant lag.
struct LagCurve {
  std::vector<double> ref_s, lag_s;  // at segment centres, reference time
  double at_ref(double t) const {
    if (ref_s.empty()) return 0.0;
    if (t <= ref_s.front()) return lag_s.front();
    if (t >= ref_s.back()) return lag_s.back();
    const auto k = static_cast<std::size_t>(std::upper_bound(ref_s.begin(), ref_s.end(), t) - ref_s.begin());
    const double f = (t - ref_s[k - 1]) / (ref_s[k] - ref_s[k - 1]);
    return lag_s[k - 1] + f * (lag_s[k] - lag_s[k - 1]);
  }
  // Reference time of an audio time (the lag changes slowly: two fixed-point steps).
  double to_ref(double audio_s) const {
    const double r = audio_s - at_ref(audio_s);
    return audio_s - at_ref(r);
  }
  double median() const {
    if (lag_s.empty()) return 0.0;
    std::vector<double> v = lag_s;
    std::nth_element(v.begin(), v.begin() + static_cast<long>(v.size() / 2), v.end());
    return v[v.size() / 2];
  }
};

// `candidates[i]`: the detected onsets (ascending) that may be expected onset i, those whose rise
// shows one of its pitches.
LagCurve estimate_lag_curve(const std::vector<std::vector<double>>& candidates, const std::vector<double>& expected,
                            double max_lag) {
  constexpr double kSegment_s = 2.0, kStep_s = 0.002, kWindow_s = 0.02, kMaxChange_s = 0.05;
  constexpr double kChangeCost = 0.1;  // hits per 2 ms of change between neighbouring segments
  if (expected.empty()) return {{0.0}, {0.0}};
  const int half = static_cast<int>(std::lround(max_lag / kStep_s));
  const int lags = 2 * half + 1;
  auto lag_of = [&](int l) { return (l - half) * kStep_s; };
  const double t0 = expected.front();
  const auto segments = static_cast<std::size_t>(std::max(1.0, std::ceil((expected.back() - t0 + 1e-9) / kSegment_s)));
  auto segment_of = [&](double t) { return std::min(segments - 1, static_cast<std::size_t>((t - t0) / kSegment_s)); };
  std::vector<std::vector<double>> hits(segments, std::vector<double>(static_cast<std::size_t>(lags), 0.0));
  std::vector<char> seen(static_cast<std::size_t>(lags));
  for (std::size_t i = 0; i < expected.size(); ++i) {
    const double t = expected[i];
    std::fill(seen.begin(), seen.end(), 0);
    for (double a : candidates[i]) {
      const double d = a - t;
      const int lo = std::max(0, static_cast<int>(std::ceil((d - kWindow_s) / kStep_s - 1e-9)) + half);
      const int hi = std::min(lags - 1, static_cast<int>(std::floor((d + kWindow_s) / kStep_s + 1e-9)) + half);
      for (int l = lo; l <= hi; ++l) seen[static_cast<std::size_t>(l)] = 1;
    }
    auto& h = hits[segment_of(t)];
    for (int l = 0; l < lags; ++l) h[static_cast<std::size_t>(l)] += seen[static_cast<std::size_t>(l)];
  }
  // Ties go to the smaller delay.
  for (auto& h : hits)
    for (int l = 0; l < lags; ++l) h[static_cast<std::size_t>(l)] -= 1e-4 * std::abs(l - half);
  const int max_change = static_cast<int>(std::lround(kMaxChange_s / kStep_s));
  std::vector<double> score = hits[0], next(static_cast<std::size_t>(lags));
  std::vector<std::vector<int>> from(segments, std::vector<int>(static_cast<std::size_t>(lags), 0));
  for (std::size_t s = 1; s < segments; ++s) {
    for (int l = 0; l < lags; ++l) {
      double best = -std::numeric_limits<double>::infinity();
      int arg = l;
      for (int p = std::max(0, l - max_change); p <= std::min(lags - 1, l + max_change); ++p) {
        const double v = score[static_cast<std::size_t>(p)] - kChangeCost * std::abs(l - p);
        if (v > best) best = v, arg = p;
      }
      next[static_cast<std::size_t>(l)] = best + hits[s][static_cast<std::size_t>(l)];
      from[s][static_cast<std::size_t>(l)] = arg;
    }
    std::swap(score, next);
  }
  std::vector<int> chosen(segments);
  chosen[segments - 1] = static_cast<int>(std::max_element(score.begin(), score.end()) - score.begin());
  for (std::size_t s = segments - 1; s > 0; --s) chosen[s - 1] = from[s][static_cast<std::size_t>(chosen[s])];
  LagCurve curve;
  std::vector<std::vector<double>> residual(segments);
  for (std::size_t i = 0; i < expected.size(); ++i) {
    const double t = expected[i];
    const std::size_t s = segment_of(t);
    const double lag = lag_of(chosen[s]);
    const auto& cand = candidates[i];
    const auto it = std::lower_bound(cand.begin(), cand.end(), t + lag - kWindow_s);
    if (it != cand.end() && *it <= t + lag + kWindow_s) residual[s].push_back(*it - (t + lag));
  }
  for (std::size_t s = 0; s < segments; ++s) {
    double lag = lag_of(chosen[s]);
    auto& r = residual[s];
    if (r.size() >= 3) {
      std::nth_element(r.begin(), r.begin() + static_cast<long>(r.size() / 2), r.end());
      lag += r[r.size() / 2];
    }
    curve.ref_s.push_back(t0 + (static_cast<double>(s) + 0.5) * kSegment_s);
    curve.lag_s.push_back(lag);
  }
  return curve;
}

// Turns unmatched pairs into errors: a missing and an extra note starting within the onset
// tolerance of each other become one wrong note (the nearest pitch is paired first).
void collect_errors(Comparison& c, double tolerance_s) {
  std::vector<char> extra_used(c.found.size(), 0);
  c.reference_status.assign(c.reference.size(), NoteStatus::kMatched);
  c.found_status.assign(c.found.size(), NoteStatus::kMatched);
  for (std::size_t r = 0; r < c.reference.size(); ++r) {
    if (c.reference_match[r] >= 0) continue;
    long best = -1;
    double best_cost = std::numeric_limits<double>::infinity();
    for (std::size_t e = 0; e < c.found.size(); ++e) {
      if (c.found_match[e] >= 0 || extra_used[e]) continue;
      const double dt = std::abs(c.found[e].onset_s - c.reference[r].onset_s);
      if (dt > tolerance_s) continue;
      const double cost = std::abs(c.found[e].pitch - c.reference[r].pitch) + dt;
      if (cost < best_cost) {
        best_cost = cost;
        best = static_cast<long>(e);
      }
    }
    NoteError err;
    err.time_s = c.reference[r].onset_s;
    err.expected_pitch = static_cast<int>(std::lround(c.reference[r].pitch));
    if (best >= 0) {
      extra_used[static_cast<std::size_t>(best)] = 1;
      err.kind = ErrorKind::kWrong;
      err.found_pitch = c.found[static_cast<std::size_t>(best)].pitch;
      c.reference_status[r] = NoteStatus::kWrong;
      c.found_status[static_cast<std::size_t>(best)] = NoteStatus::kWrong;
    } else {
      err.kind = ErrorKind::kMissing;
      c.reference_status[r] = NoteStatus::kMissing;
    }
    c.errors.push_back(err);
  }
  for (std::size_t e = 0; e < c.found.size(); ++e) {
    if (c.found_match[e] >= 0 || extra_used[e]) continue;
    c.found_status[e] = NoteStatus::kExtra;
    c.errors.push_back({c.found[e].onset_s, ErrorKind::kExtra, -1, c.found[e].pitch});
  }
  std::sort(c.errors.begin(), c.errors.end(), [](const NoteError& a, const NoteError& b) {
    return a.time_s != b.time_s ? a.time_s < b.time_s : a.expected_pitch > b.expected_pitch;
  });
}

void score_and_collect(Comparison& c, const CompareOptions& o) {
  std::vector<TimedPitch> est;
  for (const FoundNote& n : c.found) est.push_back({n.onset_s, n.offset_s, static_cast<double>(n.pitch)});
  const auto pairs = match_notes(c.reference, est, o.match);
  c.reference_match.assign(c.reference.size(), -1);
  c.found_match.assign(c.found.size(), -1);
  for (const auto& [r, e] : pairs) {
    c.reference_match[r] = static_cast<long>(e);
    c.found_match[e] = static_cast<long>(r);
  }
  c.scores = make_scores(pairs.size(), c.reference.size(), est.size());
  if (o.match.use_offsets) {
    MatchOptions with = o.match;
    with.use_offsets = true;
    c.with_offsets = make_scores(match_notes(c.reference, est, with).size(), c.reference.size(), est.size());
  }
  collect_errors(c, o.match.onset_tolerance_s);
}

// Drops the weaker of two found notes of one pitch closer than `gap_s` (one note seen twice).
void drop_doubles(std::vector<FoundNote>& notes, double gap_s) {
  std::sort(notes.begin(), notes.end(), [](const FoundNote& a, const FoundNote& b) {
    return a.pitch != b.pitch ? a.pitch < b.pitch : a.onset_s < b.onset_s;
  });
  std::vector<FoundNote> kept;
  for (const FoundNote& n : notes) {
    if (!kept.empty() && kept.back().pitch == n.pitch && n.onset_s - kept.back().onset_s < gap_s) {
      if (n.strength > kept.back().strength) kept.back() = n;
      continue;
    }
    kept.push_back(n);
  }
  std::sort(kept.begin(), kept.end(), [](const FoundNote& a, const FoundNote& b) {
    return a.onset_s != b.onset_s ? a.onset_s < b.onset_s : a.pitch > b.pitch;
  });
  notes = std::move(kept);
}

}  // namespace

const char* to_string(ErrorKind kind) {
  switch (kind) {
    case ErrorKind::kWrong:
      return "wrong";
    case ErrorKind::kMissing:
      return "missing";
    case ErrorKind::kExtra:
      return "extra";
  }
  return "?";
}

namespace {

std::vector<FoundNote> transcribe_with(const Analyser& analyser, const Spectrogram& spectrogram,
                                       const CompareOptions& o) {
  std::vector<Event> events;
  for (double t : analyser.onsets()) events.push_back({t, true, {}, 0.0f, analyser.rise_at(t), {}, {}});
  const float typical = typical_salience(events);
  std::vector<FoundNote> notes;
  for (const Event& e : events)
    for (const PitchSalience& ps : find_pitches(e.rise, {}, o.transcribe_threshold * typical, analyser.bin_hz()))
      notes.push_back({e.time_s, e.time_s + 0.1, ps.pitch, ps.salience / typical});
  drop_doubles(notes, 0.1);
  set_offsets(notes, spectrogram, analyser.audio().duration_s());
  return notes;
}

}  // namespace

std::vector<FoundNote> transcribe(const MonoAudio& audio, const CompareOptions& o) {
  const Analyser analyser(audio, o.analysis);
  return transcribe_with(analyser, analyser.spectrogram(), o);
}

namespace {

// The reference's notes in onset order, for window look-ups.
struct ReferenceIndex {
  explicit ReferenceIndex(const Score& reference) : score(reference), by_onset(reference.notes.size()) {
    for (std::size_t i = 0; i < by_onset.size(); ++i) by_onset[i] = i;
    std::sort(by_onset.begin(), by_onset.end(),
              [&](std::size_t a, std::size_t b) { return reference.notes[a].onset_s < reference.notes[b].onset_s; });
    for (std::size_t i : by_onset) sorted_onsets.push_back(reference.notes[i].onset_s);
    for (const Note& n : reference.notes) longest_s = std::max(longest_s, n.duration_s);
  }
  // The notes with onsets within `window` of `ref_time`.
  std::vector<std::size_t> near(double ref_time, double window) const {
    std::vector<std::size_t> out;
    auto it = std::lower_bound(sorted_onsets.begin(), sorted_onsets.end(), ref_time - window);
    for (; it != sorted_onsets.end() && *it <= ref_time + window; ++it)
      out.push_back(by_onset[static_cast<std::size_t>(it - sorted_onsets.begin())]);
    return out;
  }
  const Score& score;
  std::vector<std::size_t> by_onset;
  std::vector<double> sorted_onsets;
  double longest_s = 0.0;
};

// The onset-aware check of a reference's notes in analysed audio, phase by phase (check_notes
// runs them in order): the events at the detected onsets, the delay, candidate onsets where
// none was detected, their decompositions, the expected notes confirmed, the extra notes.
class NoteCheck {
 public:
  NoteCheck(const Analyser& analyser, const Score& reference, const CompareOptions& o)
      : analyser_(analyser), reference_(reference), index_(reference), o_(o), tol_(o.match.onset_tolerance_s) {
    for (const Note& n : reference.notes) expected_onsets_.push_back(n.onset_s);
    std::sort(expected_onsets_.begin(), expected_onsets_.end());
    expected_onsets_.erase(std::unique(expected_onsets_.begin(), expected_onsets_.end()), expected_onsets_.end());
    detected_ = analyser.onsets();
    // The rise at every detected onset, for the delay and the checks below.
    for (double t : detected_) {
      Event e{t, true, {}, 0.0f, {}, {}, {}};
      e.rise = analyser.rise_at(t, &e.level, &e.level_before);
      events_.push_back(std::move(e));
    }
  }

  // The delay follows the detected onsets that show one of the expected onset's pitches (at its
  // fundamental or octave band, a quarter of the onset's strongest rise), so a regular rhythm's
  // neighbouring onsets, other pitches, do not pull it. The curve may reach twice max_lag.
  void estimate_delay() {
    const double lag_range = 2.0 * o_.max_lag_s;
    std::vector<std::vector<int>> pitches(expected_onsets_.size());
    for (const Note& n : reference_.notes)
      pitches[static_cast<std::size_t>(std::lower_bound(expected_onsets_.begin(), expected_onsets_.end(), n.onset_s) -
                                       expected_onsets_.begin())]
          .push_back(n.pitch);
    std::vector<std::vector<double>> candidates(expected_onsets_.size());
    for (std::size_t i = 0; i < expected_onsets_.size(); ++i) {
      const double t = expected_onsets_[i];
      for (auto it = std::lower_bound(detected_.begin(), detected_.end(), t - lag_range - 0.02);
           it != detected_.end() && *it <= t + lag_range + 0.02; ++it) {
        const auto& rise = events_[static_cast<std::size_t>(it - detected_.begin())].rise;
        const float top = *std::max_element(rise.begin(), rise.end());
        bool shows = false;
        for (int p : pitches[i])
          for (int band_pitch : {p, p + 12})
            if (band_pitch >= kLowestBand && band_pitch <= kHighestBand &&
                rise[static_cast<std::size_t>(band_pitch - kLowestBand)] >= 0.25f * top && top > 0.0f)
              shows = true;
        if (shows) candidates[i].push_back(*it);
      }
    }
    lag_ = estimate_lag_curve(candidates, expected_onsets_, lag_range);
  }
  double lag_s() const { return lag_.median(); }

  // Candidate onsets: every detected one, plus each expected onset with none detected near it
  // (a soft note under loud ones may not move the broadband onset function); each decomposed
  // with the pitches expected near it made cheap.
  void decompose_candidates() {
    for (double t : expected_onsets_) {
      const double at = t + lag_.at_ref(t);
      const auto it = std::lower_bound(detected_.begin(), detected_.end(), at - 0.03);
      if (it == detected_.end() || *it > at + 0.03) events_.push_back({std::max(0.0, at), false, {}, 0.0f, {}, {}, {}});
    }
    std::sort(events_.begin(), events_.end(), [](const Event& a, const Event& b) { return a.time_s < b.time_s; });
    for (Event& e : events_) {
      std::vector<int> expected;
      for (std::size_t i : index_.near(lag_.to_ref(e.time_s), tol_)) expected.push_back(reference_.notes[i].pitch);
      if (!e.detected) e.rise = analyser_.rise_at(e.time_s, &e.level, &e.level_before);
      e.act = analyser_.decompose(e.rise, penalties(e.rise, expected));
      finish_event(e);
    }
    typical_ = typical_strength(events_);
    typical_sal_ = typical_salience(events_);
    used_.assign(events_.size(), {});
    confirmed_.assign(reference_.notes.size(), 0);
  }

  // Each expected note takes the candidate onset within tolerance where its pitch rises most;
  // one found note per (onset, pitch). Appends the confirmed notes to `found`.
  void confirm_expected(std::vector<FoundNote>& found) {
    std::vector<double> event_times;
    for (const Event& e : events_) event_times.push_back(e.time_s);
    for (std::size_t i : index_.by_onset) {
      const Note& n = reference_.notes[i];
      if (!in_pitch_range(n.pitch)) continue;
      const double at = n.onset_s + lag_.at_ref(n.onset_s);
      long best = -1;
      float best_a = -1.0f;
      auto it = std::lower_bound(event_times.begin(), event_times.end(), at - tol_);
      for (; it != event_times.end() && *it <= at + tol_; ++it) {
        const auto k = static_cast<std::size_t>(it - event_times.begin());
        if (std::find(used_[k].begin(), used_[k].end(), n.pitch) != used_[k].end()) continue;
        const float a = events_[k].act[pitch_index(n.pitch)];
        if (a > best_a) {
          best_a = a;
          best = static_cast<long>(k);
        }
      }
      if (best >= 0) best_a = evidence(i, events_[static_cast<std::size_t>(best)], best_a);
      if (best < 0 || best_a < o_.expected_threshold * typical_) continue;
      const auto k = static_cast<std::size_t>(best);
      used_[k].push_back(n.pitch);
      confirmed_[i] = 1;
      found.push_back({lag_.to_ref(events_[k].time_s), 0.0, n.pitch, best_a / typical_});
    }
  }

  // Extra notes: strong pitches at detected onsets that no expected note explains.
  std::vector<FoundNote> find_extras(const Spectrogram& audio_spectrogram) const {
    std::vector<FoundNote> extras;
    for (std::size_t k = 0; k < events_.size(); ++k) {
      const Event& e = events_[k];
      if (!e.detected) continue;
      const double ref_time = lag_.to_ref(e.time_s);
      // What the score explains here: the notes found at this onset and those expected near it.
      std::vector<int> known = used_[k];
      for (std::size_t i : index_.near(ref_time, 2.0 * tol_))
        if (confirmed_[i]) known.push_back(reference_.notes[i].pitch);
      const std::vector<Sounding> ringing = sounding_at(ref_time);
      constexpr int kMaxExtras = 8;
      for (const PitchSalience& ps : find_pitches(e.rise, known, o_.extra_threshold * typical_sal_, analyser_.bin_hz(),
                                                  kMaxExtras + static_cast<int>(ringing.size())))
        if (!sounding_before(e, ringing, audio_spectrogram, ps.pitch))
          extras.push_back({ref_time, 0.0, ps.pitch, ps.salience / typical_sal_});
    }
    drop_doubles(extras, 0.1);
    return extras;
  }

  const LagCurve& lag() const { return lag_; }

 private:
  // A pitch the score has sounding at an onset: its pitch and its own onset in audio time.
  struct Sounding {
    int pitch;
    double onset_audio_s;
  };

  // How much the evidence at event `ev` says reference note i sounds (`act`: the decomposition's
  // activation there), 0 when it does not.
  float evidence(std::size_t i, const Event& ev, float act) const {
    const Note& n = reference_.notes[i];
    float best_a = act;
    // The note's own lowest partials (harmonics 1 to 4) must rise, unless every one of them
    // is also a partial of another note of this onset: then (an octave above a lower note) the
    // templates give its energy to the lower note, and its band rising is all the evidence.
    const auto near = index_.near(n.onset_s, tol_);
    auto shared = [&](int band_pitch) {
      for (std::size_t j : near) {
        if (j == i) continue;
        for (int off : template_offsets())
          if (reference_.notes[j].pitch + off == band_pitch) return true;
      }
      return false;
    };
    float own = -1.0f, any = 0.0f;
    for (int band_pitch : {n.pitch, n.pitch + 12, n.pitch + 19, n.pitch + 24}) {
      if (band_pitch > kHighestBand) continue;
      const float r = ev.rise[static_cast<std::size_t>(band_pitch - kLowestBand)];
      any = std::max(any, r);
      if (!shared(band_pitch)) own = std::max(own, r);
    }
    const float floor = 0.05f * typical_;
    // Re-plucked while the same pitch still rang: a fresh pluck need not be louder than the
    // ringing one, so what sounds after the (detected) onset is the evidence instead.
    bool repeated = false;
    for (std::size_t j : index_.near(n.onset_s, 2.0))
      repeated = repeated ||
                 (j != i && reference_.notes[j].pitch == n.pitch && reference_.notes[j].onset_s < n.onset_s - tol_ &&
                  reference_.notes[j].onset_s + reference_.notes[j].duration_s > n.onset_s - tol_);
    // The ringing note was to stop here; if nothing plucked the pitch again it fades across
    // the onset, a re-pluck holds it up.
    if (repeated && ev.detected) {
      for (int band_pitch : {n.pitch, n.pitch + 12}) {
        if (band_pitch > kHighestBand) continue;
        const auto b = static_cast<std::size_t>(band_pitch - kLowestBand);
        if (ev.level[b] >= 0.8f * ev.level_before[b]) {
          own = std::max(own, ev.level[b]);
          best_a = std::max(best_a, o_.expected_threshold * typical_);
        }
      }
    }
    // In an ensemble that doubles its parts at the octave, every low partial band of a note
    // can be another note's partial but one that does not happen to rise (a string patch's
    // weak third harmonic): a fundamental band rising by at least a typical note's strength,
    // with the decomposition giving the note half of one, is its own evidence.
    const float fundamental_rise = ev.rise[static_cast<std::size_t>(n.pitch - kLowestBand)];
    if (own >= 0.0f && own < floor && fundamental_rise >= typical_ && best_a >= 0.5f * typical_) own = fundamental_rise;
    if (own >= 0.0f ? own < floor : any < 2.0f * floor)
      best_a = 0.0f;
    else if (own < 0.0f)
      best_a = std::max(best_a, o_.expected_threshold * typical_);
    return best_a;
  }

  // The notes the score has sounding at `ref_time`: a sustained instrument's vibrato, tremolo or
  // re-bowing makes onsets at pitches that already ring. Their partials are not cleared
  // beforehand (a wrong note a semitone from a ringing one, or on one of its partials, must
  // stay audible); a sounding pitch, or a band of its harmonics 2 to 4, that the search takes
  // as the strongest is used up there and not reported when its band already sounded at half
  // its level after the onset (see sounding_before). A fresh pluck of that pitch, from a note
  // confirmed on leakage alone or long decayed, stays an extra; a voice's vibrato swings a
  // band's level by 2-4x within a cycle of ~0.2 s, so the frame just before the onset alone
  // is not enough. A note missing where it was due (a slow attack) still sounds; played late,
  // it finds its band silent before the onset: an extra.
  std::vector<Sounding> sounding_at(double ref_time) const {
    std::vector<Sounding> ringing;
    const auto& sorted = index_.sorted_onsets;
    const auto upto = std::upper_bound(sorted.begin(), sorted.end(), ref_time);
    for (auto it = upto; it != sorted.begin();) {
      --it;
      if (*it < ref_time - index_.longest_s) break;
      const std::size_t i = index_.by_onset[static_cast<std::size_t>(it - sorted.begin())];
      const Note& n = reference_.notes[i];
      if (n.onset_s + n.duration_s > ref_time && (confirmed_[i] || n.onset_s < ref_time - tol_))
        ringing.push_back({n.pitch, n.onset_s + lag_.at_ref(n.onset_s)});
    }
    return ringing;
  }

  // Whether a pitch the search took at event `e` is a sounding note, or a band of its harmonics
  // 2 to 4, that had this level already: in the frame just before the onset, or in the last
  // kRecent_s of the note's sustain (from kAttack_s after its own onset, so that a note's
  // attack does not vouch for a re-pluck of its pitch just after it).
  bool sounding_before(const Event& e, const std::vector<Sounding>& ringing, const Spectrogram& audio_spectrogram,
                       int pitch) const {
    if (pitch > kHighestBand) return false;
    // The band's loudest spectrogram frame among those centred in [from_s, to_s] (audio time).
    auto loudest = [&](int band, double from_s, double to_s) {
      const double hop = audio_spectrogram.hop_s;
      float db = -200.0f;
      if (audio_spectrogram.frames == 0 || hop <= 0.0) return 0.0f;
      const auto f1 = static_cast<long>(std::floor(to_s / hop));
      for (long f = std::max(0L, static_cast<long>(std::ceil(from_s / hop)));
           f <= f1 && f < static_cast<long>(audio_spectrogram.frames); ++f)
        db = std::max(db, audio_spectrogram.at(static_cast<std::size_t>(f), band));
      return std::pow(10.0f, db / 20.0f);
    };
    const auto b = static_cast<std::size_t>(pitch - kLowestBand);
    const float after = e.level[b];
    // Spectrogram frames are as long as the pitch frames and centred on their time; the last
    // one looked at ends where the "before" frame does.
    const double last_centre = e.time_s - 0.012 - 0.5 * analyser_.pitch_window_s();
    for (const Sounding& r : ringing)
      for (int h = 1; h <= 4; ++h) {
        if (r.pitch + harmonic_offset(h) != pitch) continue;
        if (e.level_before[b] >= 0.5f * after) return true;
        const double from = std::max(last_centre - kRecent_s, r.onset_audio_s + kAttack_s);
        if (from <= last_centre && loudest(static_cast<int>(b), from, last_centre) >= 0.5f * after) return true;
      }
    return false;
  }

  const Analyser& analyser_;
  const Score& reference_;
  const ReferenceIndex index_;
  const CompareOptions& o_;
  const double tol_;
  std::vector<double> expected_onsets_, detected_;
  std::vector<Event> events_;
  LagCurve lag_;
  float typical_ = 0.0f, typical_sal_ = 0.0f;
  std::vector<std::vector<int>> used_;  // per event: the pitches found there
  std::vector<char> confirmed_;         // per reference note
};

// An expected note heard only weakly, whose band is a partial of an unexpected note found at
// the same onset and much stronger than it, was that note's partial (a wrong E2 in place of
// F2 rings at G#5 with its 10th harmonic): it is not counted as heard.
void drop_partials_of_extras(std::vector<FoundNote>& found, const std::vector<FoundNote>& extras) {
  constexpr float kWeak = 0.3f;  // of a typical note
  std::vector<char> keep(found.size(), 1);
  for (const FoundNote& x : extras)
    for (std::size_t f = 0; f < found.size(); ++f) {
      const FoundNote& n = found[f];
      if (n.onset_s != x.onset_s || n.strength >= kWeak || 2.0f * n.strength > x.strength) continue;
      for (int h = 2; h <= 16; ++h)
        if (x.pitch + static_cast<int>(std::lround(12.0 * std::log2(static_cast<double>(h)))) == n.pitch) keep[f] = 0;
    }
  std::size_t w = 0;
  for (std::size_t f = 0; f < found.size(); ++f)
    if (keep[f]) found[w++] = found[f];
  found.resize(w);
}

// The onset-aware check of `reference`'s notes in the analysed audio, and the extra notes; found
// notes in reference time (audio time - lag). `audio_spectrogram` is the analyser's. The
// reference spectrogram and the scores are left to the caller.
Comparison check_notes(const Analyser& analyser, Spectrogram audio_spectrogram, const Score& reference,
                       const CompareOptions& o, bool estimate_delay) {
  const MonoAudio& audio = analyser.audio();
  Comparison c;
  c.audio_duration_s = audio.duration_s();
  c.reference_duration_s = reference.length_s;
  for (const Note& n : reference.notes)
    c.reference.push_back({n.onset_s, n.onset_s + n.duration_s, static_cast<double>(n.pitch)});

  NoteCheck check(analyser, reference, o);
  if (estimate_delay) check.estimate_delay();
  c.lag_s = check.lag_s();
  check.decompose_candidates();
  check.confirm_expected(c.found);
  const std::vector<FoundNote> extras = check.find_extras(audio_spectrogram);
  drop_partials_of_extras(c.found, extras);
  c.found.insert(c.found.end(), extras.begin(), extras.end());
  std::sort(c.found.begin(), c.found.end(), [](const FoundNote& a, const FoundNote& b) {
    return a.onset_s != b.onset_s ? a.onset_s < b.onset_s : a.pitch > b.pitch;
  });

  c.audio_spectrogram = std::move(audio_spectrogram);
  // Offsets are measured in audio time, then brought back to reference time.
  const LagCurve& lag = check.lag();
  std::vector<double> lag_of_found;
  for (FoundNote& n : c.found) {
    lag_of_found.push_back(lag.at_ref(n.onset_s));
    n.onset_s += lag_of_found.back();
  }
  set_offsets(c.found, c.audio_spectrogram, audio.duration_s());
  for (std::size_t f = 0; f < c.found.size(); ++f) {
    c.found[f].onset_s -= lag_of_found[f];
    c.found[f].offset_s -= lag_of_found[f];
  }
  return c;
}

}  // namespace

// Unison doublings merged (see CompareOptions::unison_window_s).
Score merge_unisons(const Score& score, double window_s) {
  if (window_s <= 0.0) return score;
  Score out = score;
  out.notes.clear();
  std::vector<std::size_t> order(score.notes.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    const Note &x = score.notes[a], &y = score.notes[b];
    return x.pitch != y.pitch ? x.pitch < y.pitch : x.onset_s < y.onset_s;
  });
  double first_onset = 0.0;  // of the note kept for the current unison group
  for (std::size_t i : order) {
    const Note& n = score.notes[i];
    if (!out.notes.empty() && out.notes.back().pitch == n.pitch && n.onset_s - first_onset <= window_s) {
      Note& kept = out.notes.back();
      kept.duration_s = std::max(kept.duration_s, n.onset_s + n.duration_s - kept.onset_s);
      kept.velocity = std::max(kept.velocity, n.velocity);
      continue;
    }
    out.notes.push_back(n);
    first_onset = n.onset_s;
  }
  sort_notes(out);
  return out;
}

Comparison compare_to_score(const MonoAudio& audio, const Score& score, const CompareOptions& o) {
  const Score reference = merge_unisons(score, o.unison_window_s);
  const Analyser analyser(audio, o.analysis);
  Comparison c = check_notes(analyser, analyser.spectrogram(), reference, o, o.estimate_lag);
  c.reference_kind = "midi";
  c.reference_spectrogram = score_spectrogram(reference, c.audio_spectrogram.hop_s, reference.length_s + 0.5);
  score_and_collect(c, o);
  return c;
}

// Against audio: the reference is transcribed, its notes are carried into the audio's time along
// the alignment and checked there exactly as a score's notes are (onset-aware check, then extra
// notes), and what was found is carried back. Checking the reference's notes in the audio,
// rather than transcribing the audio on its own too, keeps the two transcriptions' errors from
// compounding: a note the reference's transcription got right is looked for with the score's
// evidence rules, whatever the audio's instrument.
Comparison compare_to_audio(const MonoAudio& audio, const MonoAudio& reference, const CompareOptions& o) {
  const Analyser a(audio, o.analysis), r(reference, o.analysis);
  // The two recordings are analysed apart (side by side where o.run_both_sides has threads): the
  // reference (spectrogram, transcription) and the audio (spectrogram, onsets). Each analyser is
  // used by one task only.
  Spectrogram audio_spec, reference_spec;
  std::vector<double> audio_onsets;
  std::vector<FoundNote> ref_notes;
  run_tasks(o.run_both_sides, 2, [&](std::size_t side) {
    if (side == 0) {
      reference_spec = r.spectrogram();
      ref_notes = transcribe_with(r, reference_spec, o);
    } else {
      audio_spec = a.spectrogram();
      audio_onsets = a.onsets();
    }
  });
  const auto coarse = align_by_chroma(audio_spec, reference_spec);
  std::vector<double> ref_onsets;
  for (const FoundNote& n : ref_notes) ref_onsets.push_back(n.onset_s);
  const auto alignment = refine_alignment(coarse, audio_onsets, ref_onsets);
  std::vector<std::pair<double, double>> inverse;  // (reference s, audio s)
  for (const auto& [at, rt] : alignment) inverse.push_back({rt, at});

  Score expected;
  for (const FoundNote& n : ref_notes) {
    Note note;
    note.onset_s = std::max(0.0, map_time(inverse, n.onset_s));
    note.duration_s = std::max(0.02, map_time(inverse, n.offset_s) - note.onset_s);
    note.pitch = n.pitch;
    note.velocity = 90;
    expected.notes.push_back(note);
  }
  sort_notes(expected);
  update_length(expected);
  Comparison c = check_notes(a, std::move(audio_spec), expected, o, false);
  c.reference_kind = "audio";
  c.transcriber = "templates";
  c.reference_duration_s = reference.duration_s();
  c.reference_spectrogram = std::move(reference_spec);
  c.alignment = alignment;
  c.reference.clear();
  for (const FoundNote& n : ref_notes) c.reference.push_back({n.onset_s, n.offset_s, static_cast<double>(n.pitch)});
  for (FoundNote& n : c.found) {
    const double on = map_time(alignment, n.onset_s);
    n.offset_s = std::max(on, map_time(alignment, n.offset_s));
    n.onset_s = on;
  }
  std::sort(c.found.begin(), c.found.end(), [](const FoundNote& x, const FoundNote& y) {
    return x.onset_s != y.onset_s ? x.onset_s < y.onset_s : x.pitch > y.pitch;
  });
  score_and_collect(c, o);
  return c;
}

namespace {

std::vector<TimedPitch> timed_notes(const Posteriorgrams& p) {
  std::vector<TimedPitch> out;
  for (const auto& n : notes_from_posteriorgrams(p))
    out.push_back({model_frame_time(n.start_frame), model_frame_time(n.end_frame), static_cast<double>(n.pitch)});
  return out;
}

// Both lists of notes, ours mapped to the reference's time by the chroma path refined with both
// sides' notes (refine_alignment_by_notes); not yet scored.
Comparison aligned_note_lists(const MonoAudio& audio, const MonoAudio& reference,
                              const std::vector<TimedPitch>& audio_notes,
                              const std::vector<TimedPitch>& reference_notes, const CompareOptions& o) {
  const Analyser a(audio, o.analysis), r(reference, o.analysis);
  Comparison c;
  c.reference_kind = "audio";
  c.transcriber = "basic-pitch";
  c.audio_duration_s = audio.duration_s();
  c.reference_duration_s = reference.duration_s();
  std::vector<FoundNote> found, ref_notes;
  for (const auto& n : audio_notes)
    found.push_back({n.onset_s, n.offset_s, static_cast<int>(std::lround(n.pitch)), 1.0f});
  for (const auto& n : reference_notes)
    ref_notes.push_back({n.onset_s, n.offset_s, static_cast<int>(std::lround(n.pitch)), 1.0f});
  c.audio_spectrogram = a.spectrogram();
  c.reference_spectrogram = r.spectrogram();
  // Both sides have pitched notes: pairs of the same pitch sharpen the chroma path.
  c.alignment = refine_alignment_by_notes(align_by_chroma(c.audio_spectrogram, c.reference_spectrogram), audio_notes,
                                          reference_notes);
  for (const FoundNote& n : ref_notes) c.reference.push_back({n.onset_s, n.offset_s, static_cast<double>(n.pitch)});
  for (FoundNote n : found) {
    const double on = map_time(c.alignment, n.onset_s);
    n.offset_s = std::max(on, map_time(c.alignment, n.offset_s));
    n.onset_s = on;
    c.found.push_back(n);
  }
  std::sort(c.found.begin(), c.found.end(), [](const FoundNote& x, const FoundNote& y) {
    return x.onset_s != y.onset_s ? x.onset_s < y.onset_s : x.pitch > y.pitch;
  });
  return c;
}

}  // namespace

Comparison compare_to_audio_learned(const MonoAudio& audio, const MonoAudio& reference, const BasicPitch& model,
                                    const std::vector<TimedPitch>* audio_notes, const CompareOptions& o) {
  const Posteriorgrams post = model.posteriorgrams(resample(reference, kBasicPitchRate));
  if (audio_notes) return compare_to_audio_learned(audio, reference, post, *audio_notes, o);
  return compare_to_audio_learned(audio, reference, post,
                                  timed_notes(model.posteriorgrams(resample(audio, kBasicPitchRate))), o);
}

Comparison compare_to_audio_learned(const MonoAudio& audio, const MonoAudio& reference, const Posteriorgrams& post,
                                    const std::vector<TimedPitch>& ours, const CompareOptions& o) {
  const auto blind = timed_notes(post);
  // Align on the blind transcription, then check each of our notes in the reference's onset
  // posteriorgram where the alignment puts it (as a score's notes are checked in audio): a note
  // is in the reference when the onset posterior of its pitch peaks above `learned_evidence`
  // within the onset tolerance, at the peak's time. The blind notes no note of ours explains
  // (same pitch within the tolerance) are the reference's other notes.
  Comparison c = aligned_note_lists(audio, reference, ours, blind, o);
  if (o.learned_evidence <= 0.0f || post.frames == 0) {
    score_and_collect(c, o);
    return c;
  }
  std::vector<double> frame_s(post.frames);
  for (std::size_t f = 0; f < post.frames; ++f) frame_s[f] = model_frame_time(static_cast<int>(f));
  const double tol = o.match.onset_tolerance_s;
  std::vector<TimedPitch> confirmed;
  for (const FoundNote& n : c.found) {  // our notes, reference time
    const int bin = n.pitch - kBasicPitchLowestMidi;
    if (bin < 0 || bin >= kBasicPitchNotes) continue;
    const auto lo =
        static_cast<std::size_t>(std::lower_bound(frame_s.begin(), frame_s.end(), n.onset_s - tol) - frame_s.begin());
    float best = 0.0f;
    std::size_t at = lo;
    for (std::size_t f = lo; f < post.frames && frame_s[f] <= n.onset_s + tol; ++f) {
      const float v = post.onset[f * kBasicPitchNotes + static_cast<std::size_t>(bin)];
      if (v > best) best = v, at = f;
    }
    if (best >= o.learned_evidence) confirmed.push_back({frame_s[at], n.offset_s, static_cast<double>(n.pitch)});
  }
  // A blind note is explained by a confirmed one of its pitch starting with it, by one ringing
  // at its pitch (a sustained note re-detected), or by one ringing whose partial it sits on or
  // an octave under (the transcriber's harmonic and octave errors: FluidSynth's guitar gives it
  // many). A note rings a little past its written end (release, reverb): the next note's attack
  // there makes the transcriber see it again.
  constexpr double kRelease_s = 0.1;
  static constexpr int kPartialOffsets[] = {-12, 12, 19, 24, 28, 31, 34, 36};
  std::vector<TimedPitch> reference_notes = confirmed;
  for (const TimedPitch& b : blind) {
    const bool explained = std::any_of(confirmed.begin(), confirmed.end(), [&](const TimedPitch& x) {
      if (x.pitch == b.pitch && std::abs(x.onset_s - b.onset_s) <= tol) return true;
      const bool ringing = b.onset_s >= x.onset_s - tol && b.onset_s < x.offset_s + kRelease_s;
      if (!ringing) return false;
      const double d = b.pitch - x.pitch;
      return d == 0.0 ||
             std::any_of(std::begin(kPartialOffsets), std::end(kPartialOffsets), [&](int k) { return d == k; });
    });
    if (!explained) reference_notes.push_back(b);
  }
  std::sort(reference_notes.begin(), reference_notes.end(), [](const TimedPitch& x, const TimedPitch& y) {
    return x.onset_s != y.onset_s ? x.onset_s < y.onset_s : x.pitch < y.pitch;
  });
  c.reference = std::move(reference_notes);
  score_and_collect(c, o);
  return c;
}

Comparison compare_note_lists(const MonoAudio& audio, const MonoAudio& reference,
                              const std::vector<TimedPitch>& audio_notes,
                              const std::vector<TimedPitch>& reference_notes, const CompareOptions& o) {
  Comparison c = aligned_note_lists(audio, reference, audio_notes, reference_notes, o);
  score_and_collect(c, o);
  return c;
}

}  // namespace gtr::compare
