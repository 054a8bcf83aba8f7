#include "cost_model.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdio>
#include <limits>
#include <unordered_map>

namespace gtr::fingering::detail {

namespace {

// Distances enter the finger cost in units of this length: about one fret's width in the 5th
// position, so that a stretch of one fret costs about lambda * alpha.
constexpr double kStretchUnitMm = 30.0;
// Reaching across the strings is mostly done by curling the finger, far cheaper than stretching
// along the neck: the across-string component of d is weighted down by this factor.
constexpr double kAcrossWeight = 0.3;

}  // namespace

CostModel::CostModel(const Fretboard& board, const HandModel& hand)
    : board_(board), hand_(hand), positions_(board.max_fret()), max_fret_(board.max_fret()) {
  const int capo = board_.spec().capo;
  // Press point y of every fret (the nut/capo for fret 0), and beyond the last fret for the rest
  // points of fingers of a hand at the top of the neck.
  const int far = max_fret_ + kFingers + 2;
  std::vector<double> y_any(static_cast<std::size_t>(far + 1));
  for (int f = 0; f <= far; ++f) {
    if (f == 0) {
      y_any[0] = board_.fret_y_mm(capo);
    } else {
      double wire = board_.fret_y_mm(f + capo), prev = board_.fret_y_mm(f + capo - 1);
      y_any[static_cast<std::size_t>(f)] = wire - 0.25 * (wire - prev);
    }
  }
  stopped_y_.assign(y_any.begin(), y_any.begin() + max_fret_ + 1);
  rest_y_.assign(static_cast<std::size_t>(positions_ + 1), 0.0);
  position_cost_.assign(static_cast<std::size_t>(positions_ + 1), 0.0);
  for (int c = 1; c <= positions_; ++c) {
    rest_y_[static_cast<std::size_t>(c)] = y_any[static_cast<std::size_t>(c)];
    position_cost_[static_cast<std::size_t>(c)] =
        hand_.height_cost_per_cm * (y_any[static_cast<std::size_t>(c)] / 10.0) +
        hand_.position_band_cost[static_cast<std::size_t>(position_band(c))];
  }
  press_x_.assign(static_cast<std::size_t>(spot_code(kStrings, 31)) + 1, 0.0);
  for (int s = 1; s <= kStrings; ++s)
    for (int f = 0; f <= std::min(max_fret_, 31); ++f)
      press_x_[static_cast<std::size_t>(spot_code(s, f))] =
          board_.string_x_mm(s, stopped_y_[static_cast<std::size_t>(f)]);
  // The searches ask for the same few hundred spots' travel times millions of times.
  finger_travel_s_.assign(kSpotCodes * kSpotCodes, 0.0);
  for (int s = 1; s <= kStrings; ++s)
    for (int f = 0; f <= std::min(max_fret_, 31); ++f)
      for (int s2 = 1; s2 <= kStrings; ++s2)
        for (int f2 = 0; f2 <= std::min(max_fret_, 31); ++f2) {
          const auto from = static_cast<std::size_t>(spot_code(s, f)), to = static_cast<std::size_t>(spot_code(s2, f2));
          const double dx = press_x_[from] - press_x_[to];
          const double dy = stopped_y_[static_cast<std::size_t>(f)] - stopped_y_[static_cast<std::size_t>(f2)];
          finger_travel_s_[from * kSpotCodes + to] =
              std::clamp(kMinJerkPeakSpeed * std::sqrt(dx * dx + dy * dy) / hand_.finger_speed_mm_s,
                         hand_.finger_travel_min_s, finger_travel_max_s_);
        }
  move_cost_[0] = hand_.finger_move_cost;
  move_cost_[1] = hand_.finger_move_cost + hand_.finger_slide_cost;
  move_cost_[2] = hand_.finger_move_cost + hand_.finger_cross_cost;
  move_cost_[3] = move_cost_[1] + hand_.finger_cross_cost;
  for (int d = -kStrings; d <= kStrings; ++d)
    top_change_cost_[static_cast<std::size_t>(d + kStrings)] = hand_.top_string_change_cost * std::abs(d);
  for (unsigned m = 0; m < 64; ++m) cut_cost_[m] = hand_.cut_sustain_cost * strings_in(m);
  const auto row = static_cast<std::size_t>(positions_ + 1);
  shift_cost_.assign(row * row, 0.0);
  for (int a = 1; a <= positions_; ++a)
    for (int b = 1; b <= positions_; ++b) {
      const double cm = std::abs(rest_y_[static_cast<std::size_t>(b)] - rest_y_[static_cast<std::size_t>(a)]) / 10.0;
      shift_cost_[static_cast<std::size_t>(a) * row + static_cast<std::size_t>(b)] =
          hand_.shift_cost_fixed + hand_.shift_cost_per_cm * cm +
          hand_.shift_distance_cost[static_cast<std::size_t>(shift_band(std::abs(b - a)))];
    }
  // Minimum-jerk shift times between the hand's frets (the motion measures a shift between fret
  // wires), under the hand's limits (HandLimits, the motion's).
  shift_time_s_.assign(row * row, 0.0);
  for (int a = 1; a <= positions_; ++a)
    for (int b = 1; b <= positions_; ++b) {
      const double d = std::abs(board_.fret_y_mm(b + capo) - board_.fret_y_mm(a + capo));
      shift_time_s_[static_cast<std::size_t>(a) * row + static_cast<std::size_t>(b)] = hand_.limits.shift_duration_s(d);
    }
  finger_cost_.assign(static_cast<std::size_t>(kFingers) * static_cast<std::size_t>(positions_ + 1) * (kStrings + 1) *
                          static_cast<std::size_t>(max_fret_ + 1),
                      hand_.large_cost);
  stretch_.assign(finger_cost_.size(), 0.0);
  forward_.assign(finger_cost_.size(), 0);
  for (int fi = 0; fi < kFingers; ++fi) {
    const FingerParams& p = hand_.finger[static_cast<std::size_t>(fi)];
    for (int c = 1; c <= positions_; ++c) {
      for (int s = 1; s <= kStrings; ++s) {
        // Rest point of finger fi+1: behind fret c + fi, above the middle of the strings (x = 0);
        // on the treble strings the fingers curl and their spread along the neck narrows (see
        // HandModel::finger_curl_frets): the index stays, the little finger moves most.
        const double shift = -hand_.finger_curl_frets * std::max(0.0, (3.5 - s) / 2.5) * fi / (kFingers - 1.0);
        const double at = std::clamp(c + fi + shift, 0.0, static_cast<double>(far));
        const auto lo_f = static_cast<std::size_t>(std::floor(at));
        const std::size_t hi_f = std::min(lo_f + 1, static_cast<std::size_t>(far));
        const double rest_y = y_any[lo_f] + (at - std::floor(at)) * (y_any[hi_f] - y_any[lo_f]);
        for (int f = 1; f <= max_fret_; ++f) {
          const Vec2mm target{board_.string_x_mm(s, stopped_y_[static_cast<std::size_t>(f)]),
                              stopped_y_[static_cast<std::size_t>(f)]};
          const double dx = kAcrossWeight * target.x, dy = target.y - rest_y;
          const double d = std::sqrt(dx * dx + dy * dy) / kStretchUnitMm;
          const double w = dy >= 0.0 ? p.alpha : p.beta;
          const std::size_t at_i = index(fi, c, s, f);
          stretch_[at_i] = p.lambda * std::pow(d, p.m);
          forward_[at_i] = dy >= 0.0;
          finger_cost_[at_i] = w * stretch_[at_i] +
                               hand_.finger_offset_cost[static_cast<std::size_t>(fi * 5 + offset(fi + 1, c, f) + 2)];
        }
      }
    }
  }
}

int CostModel::candidates(int pitch, std::array<StringFret, kStrings>& out) const {
  int n = 0;
  for (int s = 1; s <= kStrings; ++s) {
    const int f = pitch - board_.open_pitch(s);
    if (f >= 0 && f <= max_fret_) out[static_cast<std::size_t>(n++)] = {s, f};
  }
  return n;
}

bool CostModel::holdable(const Voicing& v) const {
  if (v.fretted == 0) return true;
  return stopped_y_[static_cast<std::size_t>(v.fmax)] - stopped_y_[static_cast<std::size_t>(v.fmin)] <= hand_.span_mm();
}

void CostModel::position_range(const Voicing& v, int& lo, int& hi) const {
  if (v.fretted == 0) {
    lo = 1;
    hi = positions_;
    return;
  }
  // The index at most HandModel::index_reach_back_frets above the lowest stopped note (reaching
  // back), the little finger at most one fret short of the highest (reaching forward).
  lo = std::max(1, std::min(v.fmin, v.fmax - kFingers));
  hi = std::min(positions_, v.fmin + static_cast<int>(hand_.index_reach_back_frets));
  if (lo > hi) lo = hi;
}

Fingered CostModel::resolve(int c, const Voicing& v) const {
  const double L = hand_.large_cost;
  const double open = open_cost(c);
  const int n = std::clamp(v.n, 0, kMaxChord);
  // The stopped notes; open strings need no finger.
  std::array<int, kMaxChord> stopped{};
  int ns = 0;
  double opens = 0.0;  // ... and where each string is played (string_band_cost)
  for (int k = 0; k < n; ++k) {
    if (v.unison_copies & (1u << k)) continue;  // sounds with the note it copies
    opens += string_band_cost(v.string[static_cast<std::size_t>(k)], c);
    if (v.fret[static_cast<std::size_t>(k)] == 0)
      opens += open;
    else
      stopped[static_cast<std::size_t>(ns++)] = k;
  }
  // A unison copy takes the finger of the first note on its string (that note's press sounds both).
  auto copy_fingers = [&](Fingered& fg) {
    if (!v.unison_copies) return;
    for (int k = 0; k < n; ++k) {
      if (!(v.unison_copies & (1u << k))) continue;
      for (int j = 0; j < k; ++j)
        if (v.string[static_cast<std::size_t>(j)] == v.string[static_cast<std::size_t>(k)]) {
          fg.finger[static_cast<std::size_t>(k)] = fg.finger[static_cast<std::size_t>(j)];
          break;
        }
    }
  };

  // The cheapest way to give the stopped notes not in `skip` distinct fingers from `free`
  // (bit i = finger i), by trying them all: at most four notes on four fingers, 24 ways.
  // (A greedy pass from the high string down would hand the treble note the finger a bass note at
  // the same fret needs, as in the A minor or E major shapes.)
  auto assign = [&](unsigned free, unsigned skip, std::array<std::int8_t, kMaxChord>& finger) -> double {
    std::array<int, kMaxChord> todo{};
    int m = 0;
    for (int j = 0; j < ns; ++j)
      if (!(skip & (1u << stopped[static_cast<std::size_t>(j)])))
        todo[static_cast<std::size_t>(m++)] = stopped[static_cast<std::size_t>(j)];
    if (m == 0) return 0.0;
    std::array<double, kMaxChord*(kFingers + 1)> g{};  // g[j * 5 + i]
    for (int j = 0; j < m; ++j) {
      const auto k = static_cast<std::size_t>(todo[static_cast<std::size_t>(j)]);
      for (int i = 1; i <= kFingers; ++i)
        g[static_cast<std::size_t>(j * (kFingers + 1) + i)] =
            finger_cost(i, c, v.string[k], v.fret[k]) + hand_.finger[static_cast<std::size_t>(i - 1)].use;
    }
    double best = std::numeric_limits<double>::infinity();
    std::array<int, kMaxChord> cur{}, arg{};
    auto dfs = [&](auto&& self, int j, unsigned avail, double acc) -> void {
      if (acc >= best) return;
      if (j == m) {
        best = acc;
        arg = cur;
        return;
      }
      if (avail == 0) {  // more stopped notes than fingers: the least bad is a doubled little finger
        cur[static_cast<std::size_t>(j)] = kFingers;
        self(self, j + 1, avail, acc + L);
        return;
      }
      for (int i = 1; i <= kFingers; ++i) {
        if (!(avail & (1u << i))) continue;
        cur[static_cast<std::size_t>(j)] = i;
        self(self, j + 1, avail & ~(1u << i), acc + g[static_cast<std::size_t>(j * (kFingers + 1) + i)]);
      }
    };
    dfs(dfs, 0, free, 0.0);
    for (int j = 0; j < m; ++j)
      finger[static_cast<std::size_t>(todo[static_cast<std::size_t>(j)])] =
          static_cast<std::int8_t>(arg[static_cast<std::size_t>(j)]);
    return best + hand_.press_cost * m;
  };

  Fingered plain;
  plain.cost = position_cost(c) + opens + assign(0x1Eu, 0u, plain.finger);

  // Barre: the index flat across the strings stopped at the lowest fret, when two or more are.
  int at_min = 0, top = kStrings + 1, bottom = 0;
  unsigned under = 0;
  for (int k = 0; k < n; ++k)
    if (v.fret[static_cast<std::size_t>(k)] == v.fmin && v.fmin > 0 && !(v.unison_copies & (1u << k))) {
      ++at_min;
      under |= 1u << k;
      top = std::min(top, static_cast<int>(v.string[static_cast<std::size_t>(k)]));
      bottom = std::max(bottom, static_cast<int>(v.string[static_cast<std::size_t>(k)]));
    }
  if (at_min >= 2) {
    bool blocked = false;  // an open string under the barre cannot sound
    for (int k = 0; k < n; ++k) {
      const int s = v.string[static_cast<std::size_t>(k)];
      if (v.fret[static_cast<std::size_t>(k)] == 0 && s >= top && s <= bottom) blocked = true;
    }
    if (!blocked) {
      Fingered b;
      b.barre = true;
      for (int k = 0; k < n; ++k)
        if (under & (1u << k)) b.finger[static_cast<std::size_t>(k)] = 1;
      b.cost = position_cost(c) + opens + hand_.barre_cost + hand_.barre_per_string * (bottom - top + 1) +
               finger_cost(1, c, bottom, v.fmin) + hand_.finger[0].use + hand_.press_cost +
               assign(0x1Cu, under, b.finger);
      if (b.cost < plain.cost) {
        copy_fingers(b);
        return b;
      }
    }
  }
  copy_fingers(plain);
  return plain;
}

void CostModel::voicings(const int* pitches, int n, std::vector<Voicing>& out) const {
  const std::size_t first = out.size();
  const int m = std::min(n, kMaxChord);
  std::array<std::array<StringFret, kStrings>, kMaxChord> cands{};
  std::array<int, kMaxChord> count{};
  for (int k = 0; k < m; ++k)
    count[static_cast<std::size_t>(k)] = candidates(pitches[k], cands[static_cast<std::size_t>(k)]);

  Voicing cur;
  cur.n = m;
  auto finish = [&](Voicing v) {
    v.fmin = 0;
    v.fmax = 0;
    v.fretted = 0;
    int s_hi = kStrings + 1, s_lo = 0;
    for (int k = 0; k < v.n; ++k) {
      const int f = v.fret[static_cast<std::size_t>(k)];
      if (f == 0 || (v.unison_copies & (1u << k))) continue;
      v.fmin = v.fretted == 0 ? f : std::min(v.fmin, f);
      v.fmax = std::max(v.fmax, f);
      ++v.fretted;
      s_hi = std::min(s_hi, static_cast<int>(v.string[static_cast<std::size_t>(k)]));
      s_lo = std::max(s_lo, static_cast<int>(v.string[static_cast<std::size_t>(k)]));
    }
    v.blend = v.fretted ? static_cast<float>(std::clamp((s_hi + s_lo - 2) / 10.0, 0.0, 1.0)) : 0.5f;
    v.top_string = kStrings;
    for (int k = 0; k < v.n; ++k) v.top_string = std::min(v.top_string, v.string[static_cast<std::size_t>(k)]);
    v.holdable = holdable(v) && !v.doubled;
    out.push_back(v);
  };
  // Unisons (the same pitch twice at once, as two voices of an arrangement meet): besides a string
  // each, where the hand can hold that, each copy played on the string and fret of the first note
  // of its pitch (lead[k]): one press, one string, the two written notes sounding once.
  std::uint8_t copies = 0;
  std::array<int, kMaxChord> lead{};
  for (int k = 0; k < m; ++k) {
    lead[static_cast<std::size_t>(k)] = k;
    for (int j = 0; j < k; ++j)
      if (pitches[j] == pitches[k]) {
        copies = static_cast<std::uint8_t>(copies | (1u << k));
        lead[static_cast<std::size_t>(k)] = j;
        break;
      }
  }
  // Depth-first over the notes, each on a string no other note of the chord has taken (but the
  // unison copies of cur.unison_copies, which take their first note's).
  auto dfs = [&](auto&& self, int k, std::uint8_t mask) -> void {
    if (k == m) {
      cur.string_mask = mask;
      finish(cur);
      return;
    }
    const auto ks = static_cast<std::size_t>(k);
    if (cur.unison_copies & (1u << k)) {
      cur.string[ks] = cur.string[static_cast<std::size_t>(lead[ks])];
      cur.fret[ks] = cur.fret[static_cast<std::size_t>(lead[ks])];
      self(self, k + 1, mask);
      return;
    }
    for (int j = 0; j < count[ks]; ++j) {
      const StringFret sf = cands[ks][static_cast<std::size_t>(j)];
      const auto bit = static_cast<std::uint8_t>(1u << (sf.string - 1));
      if (mask & bit) continue;
      cur.string[ks] = static_cast<std::int8_t>(sf.string);
      cur.fret[ks] = static_cast<std::int8_t>(sf.fret);
      self(self, k + 1, static_cast<std::uint8_t>(mask | bit));
    }
  };
  dfs(dfs, 0, 0);
  if (copies) {
    cur.unison_copies = copies;
    dfs(dfs, 0, 0);
  }
  if (out.size() == first) {
    // No way with one note per string: each note on its lowest fret, doubled where it must be.
    Voicing v;
    v.n = m;
    v.doubled = true;
    for (int k = 0; k < m; ++k) {
      const auto ks = static_cast<std::size_t>(k);
      StringFret best{1, 0};
      int best_fret = 1 << 20;
      for (int j = 0; j < count[ks]; ++j)
        if (cands[ks][static_cast<std::size_t>(j)].fret < best_fret)
          best = cands[ks][static_cast<std::size_t>(j)], best_fret = best.fret;
      v.string[ks] = static_cast<std::int8_t>(best.string);
      v.fret[ks] = static_cast<std::int8_t>(best.fret);
      v.string_mask = static_cast<std::uint8_t>(v.string_mask | (1u << (best.string - 1)));
    }
    finish(v);
  }
}

namespace {

// Rehearsal feedback: every event holding an avoided note gets a private copy of its shared options
// (same order, so the per-position starts are the shared ones), the options that play the note the
// avoided way priced `cost` more.
void price_avoided(EventTable& t, const Score& score, double cost, const std::vector<AvoidedFingering>& avoid) {
  std::vector<std::uint32_t> event_of(score.notes.size(), UINT32_MAX);
  for (std::size_t e = 0; e < t.events.size(); ++e)
    for (std::size_t idx : t.events[e]) event_of[idx] = static_cast<std::uint32_t>(e);
  std::vector<std::vector<const AvoidedFingering*>> per_event(t.events.size());
  for (const AvoidedFingering& a : avoid)
    if (a.note < event_of.size() && event_of[a.note] != UINT32_MAX) per_event[event_of[a.note]].push_back(&a);
  const std::size_t row = static_cast<std::size_t>(t.positions + 2);
  for (std::size_t e = 0; e < t.events.size(); ++e) {
    if (per_event[e].empty()) continue;
    const std::uint32_t shared = t.proto[e];
    std::vector<Option> opts = t.protos[shared];
    const auto& ev = t.events[e];
    for (Option& o : opts)
      for (const AvoidedFingering* a : per_event[e])
        for (int k = 0; k < o.v.n; ++k) {
          const auto ks = static_cast<std::size_t>(k);
          if (ev[ks] == a->note && o.v.string[ks] == a->string && o.v.fret[ks] == a->fret &&
              o.fing.finger[ks] == a->finger)
            o.cost += cost;
        }
    t.proto[e] = static_cast<std::uint32_t>(t.protos.size());
    t.protos.push_back(std::move(opts));
    for (std::size_t c = 0; c < row; ++c) {
      const std::uint32_t start = t.proto_c_start[shared * row + c];
      t.proto_c_start.push_back(start);
    }
  }
}

// EventTable::unreached and reach_price whole (the fit), from PhraseReach's counts.
void price_phrase_reach(EventTable& t, const CostModel& model, PhraseReach& reach) {
  const HandModel& hand = model.hand();
  bool priced = false;
  for (double w : hand.phrase_reach_cost) priced = priced || w != 0.0;
  const std::size_t E = t.events.size();
  const auto row = static_cast<std::size_t>(EventTable::reach_keys(t.positions));
  t.unreached.assign(E * row * kReachScales, 0.0f);
  if (priced) t.reach_price.assign(E * row, 0.0);
  for (std::size_t e = 0; e < E; ++e) {
    if (priced) std::copy_n(reach.prices(t, e), row, t.reach_price.begin() + static_cast<std::ptrdiff_t>(e * row));
    for (int k = 0; k < kReachScales; ++k) {
      double around = 0.0;
      const std::int32_t* reached = nullptr;
      if (!reach.scale(t, e, k, around, reached)) continue;
      const double inv = 1.0 / around;
      for (std::size_t key = 0; key < row; ++key)
        t.unreached[(e * row + key) * kReachScales + static_cast<std::size_t>(k)] =
            static_cast<float>(1.0 - reached[key] * inv);
    }
  }
}

}  // namespace

EventTable build_event_table(const Score& score, const CostModel& model, double chord_tolerance_s,
                             const std::vector<AvoidedFingering>& avoid, bool phrase_features) {
  EventTable t;
  t.events = group_events(score, chord_tolerance_s);
  const std::size_t E = t.events.size();
  const int C = model.positions();
  t.onset_s.resize(E);
  t.proto.resize(E);
  t.ringing_notes.resize(E);
  t.positions = C;
  std::vector<Voicing> vs;
  std::array<int, kMaxChord> pitches{};
  // Pieces repeat their chords and notes: the options of a pitch sequence (everything but which
  // strings still ring at the next event) are built once and shared. Key: the pitches, 7 bits each.
  std::unordered_map<std::uint64_t, std::uint32_t> proto_of;
  for (std::size_t e = 0; e < E; ++e) {
    const auto& ev = t.events[e];
    t.onset_s[e] = score.notes[ev.front()].onset_s;
    const int n = static_cast<int>(std::min<std::size_t>(ev.size(), kMaxChord));
    std::uint64_t key = static_cast<std::uint64_t>(n);
    for (int k = 0; k < n; ++k) {
      pitches[static_cast<std::size_t>(k)] = score.notes[ev[static_cast<std::size_t>(k)]].pitch;
      key = (key << 7) | static_cast<std::uint64_t>(pitches[static_cast<std::size_t>(k)] & 0x7f);
    }
    auto [it, fresh] = proto_of.try_emplace(key, static_cast<std::uint32_t>(t.protos.size()));
    if (fresh) {
      auto& opts = t.protos.emplace_back();
      vs.clear();
      model.voicings(pitches.data(), n, vs);
      {
        std::size_t n_opts = 0;
        for (const Voicing& v : vs) {
          int lo = 1, hi = C;
          model.position_range(v, lo, hi);
          n_opts += static_cast<std::size_t>(hi - lo + 1);
        }
        opts.reserve(n_opts);
      }
      for (const Voicing& v : vs) {
        int lo = 1, hi = C;
        model.position_range(v, lo, hi);
        for (int c = lo; c <= hi; ++c) {
          Option o;
          o.v = v;
          o.c = c;
          o.fing = model.resolve(c, v);
          o.cost = o.fing.cost + model.voicing_extra(v);
          for (int k = 0; k < v.n; ++k) {
            const int fi = o.fing.finger[static_cast<std::size_t>(k)];
            if (fi > 0)
              o.spot[static_cast<std::size_t>(fi - 1)] =
                  spot_code(v.string[static_cast<std::size_t>(k)], v.fret[static_cast<std::size_t>(k)]);
          }
          opts.push_back(o);
        }
      }
      // Options far costlier than the event's best can never pay for themselves through the
      // context costs (a shift across the whole neck and cut notes on every string cost less).
      double cheapest = std::numeric_limits<double>::infinity();
      for (const Option& o : opts) cheapest = std::min(cheapest, o.cost);
      const double keep_below = cheapest + model.hand().prune_margin;
      opts.erase(std::remove_if(opts.begin(), opts.end(), [&](const Option& o) { return o.cost > keep_below; }),
                 opts.end());
      std::stable_sort(opts.begin(), opts.end(), [](const Option& a, const Option& b) { return a.c < b.c; });
      std::size_t j = 0;
      for (int c = 0; c <= C + 1; ++c) {
        while (j < opts.size() && opts[j].c < c) ++j;
        t.proto_c_start.push_back(static_cast<std::uint32_t>(j));
      }
    }
    t.proto[e] = it->second;
    // Which notes still sound when the next event starts (for the cut-sustain context cost).
    const double next_onset = e + 1 < E ? score.notes[t.events[e + 1].front()].onset_s : 1e300;
    unsigned ringing = 0;  // bit k: the event's k-th note
    for (int k = 0; k < n; ++k) {
      const Note& note = score.notes[ev[static_cast<std::size_t>(k)]];
      if (note.onset_s + note.duration_s > next_onset + kCutToleranceS) ringing |= 1u << k;
    }
    t.ringing_notes[e] = static_cast<std::uint8_t>(ringing);
  }
  if (!avoid.empty()) price_avoided(t, score, model.hand().avoid_cost, avoid);
  t.proto_views.resize(t.protos.size());
  for (std::size_t p = 0; p < t.protos.size(); ++p)
    for (const Option& o : t.protos[p]) t.proto_views[p].push_back(view_of(o));
  bool priced = false;
  for (double w : model.hand().phrase_reach_cost) priced = priced || w != 0.0;
  if (phrase_features) {
    PhraseReach reach(score, model, C);
    price_phrase_reach(t, model, reach);
  } else if (priced) {
    t.lazy_reach = std::make_shared<PhraseReach>(score, model, C);
    if (EventTable::reach_keys(C) <= 64) {
      t.proto_reach_keys.assign(t.protos.size(), 0);
      for (std::size_t p = 0; p < t.protos.size(); ++p)
        for (const Option& o : t.protos[p]) t.proto_reach_keys[p] |= std::uint64_t{1} << t.reach_key(o);
    }
  }
  return t;
}

PhraseReach::PhraseReach(const Score& score, const CostModel& model, int positions)
    : score_(&score),
      model_(&model),
      row_(static_cast<std::size_t>(EventTable::reach_keys(positions))),
      sums_(kSums * (row_ + 1), 0),
      rows_(kRows * row_, 0.0),
      row_event_(kRows, SIZE_MAX),
      reached_(row_),
      at_(row_),
      reaching_(kPitches * row_),
      pitch_reached_(kPitches, -1) {}

void PhraseReach::cover(const EventTable& t, std::size_t a, std::size_t b) {
  // Differences of sums from any common start are the same counts: restart where the ring has no
  // continuation.
  if (!any_ || a < lo_ || a > hi_) {
    lo_ = hi_ = a;
    std::fill_n(sums(a), row_ + 1, 0u);
    any_ = true;
  }
  while (hi_ < b) {
    const std::uint32_t* prev = sums(hi_);
    std::uint32_t* next = sums(hi_ + 1);
    std::copy_n(prev, row_ + 1, next);
    for (std::size_t idx : t.events[hi_]) {
      const char* at = keys_reaching(score_->notes[idx].pitch, t.positions);
      if (!at) continue;
      ++next[row_];
      for (std::size_t key = 0; key < row_; ++key) next[key] += static_cast<std::uint32_t>(at[key]);
    }
    ++hi_;
    if (hi_ - lo_ >= kSums) ++lo_;
  }
}

const char* PhraseReach::keys_reaching(int pitch, int C) {
  const bool cached = pitch >= 0 && pitch < kPitches;
  char* at = cached ? &reaching_[static_cast<std::size_t>(pitch) * row_] : at_.data();
  if (cached && pitch_reached_[static_cast<std::size_t>(pitch)] >= 0)
    return pitch_reached_[static_cast<std::size_t>(pitch)] ? at : nullptr;
  std::array<StringFret, kStrings> cands{};
  const int n = model_->candidates(pitch, cands);
  std::fill_n(at, row_, 0);
  for (int k = 0; k < n; ++k) {
    const int f = cands[static_cast<std::size_t>(k)].fret;
    if (f == 0) {
      std::fill_n(at, row_, 1);
      break;
    }
    // The hand at c: frets c - 1 .. c + 4 (its four and a fret of stretch either side).
    for (int c = std::max(1, f - 4); c <= std::min(f + 1, C); ++c) at[static_cast<std::size_t>(c)] = 1;
    // A stopped voicing whose middle fret is m: m - 3 .. m + 3.
    for (int m = std::max(1, f - 3); m <= std::min(f + 3, C); ++m) at[static_cast<std::size_t>(C + 1 + m)] = 1;
  }
  if (cached) pitch_reached_[static_cast<std::size_t>(pitch)] = n > 0;
  return n > 0 ? at : nullptr;
}

bool PhraseReach::scale(const EventTable& t, std::size_t e, int k, double& around, const std::int32_t*& reached) {
  const std::size_t E = t.events.size(), w = kReachEvents[static_cast<std::size_t>(k)];
  const std::size_t lo = e > w ? e - w : 0, hi = std::min(E, e + w + 1);
  const std::size_t far = kReachEvents.back();
  cover(t, e > far ? e - far : 0, std::min(E, e + far + 1));
  const std::uint32_t *r_hi = sums(hi), *r_lo = sums(lo), *r_after = sums(e + 1), *r_at = sums(e);
  around = r_hi[row_] - r_lo[row_] - (r_after[row_] - r_at[row_]);
  if (around <= 0) return false;
  // The notes around reached from each key (whole-array loops: the compiler vectorises them).
  for (std::size_t key = 0; key < row_; ++key)
    reached_[key] = static_cast<std::int32_t>(r_hi[key] - r_lo[key] - (r_after[key] - r_at[key]));
  reached = reached_.data();
  return true;
}

const double* PhraseReach::prices(const EventTable& t, std::size_t e) {
  double* price = &rows_[(e % kRows) * row_];
  if (row_event_[e % kRows] == e) return price;
  // scale()'s counts for every scale in one pass over the keys, each price summed in scale order
  // as one pass per scale would. A scale with no notes around adds +0.0 (its weights zero), which
  // leaves a sum that started at +0.0 as it was.
  const std::size_t E = t.events.size(), far = kReachEvents.back();
  cover(t, e > far ? e - far : 0, std::min(E, e + far + 1));
  const std::uint32_t *r_after = sums(e + 1), *r_at = sums(e);
  std::array<const std::uint32_t*, kReachScales> r_hi{}, r_lo{};
  std::array<double, kReachScales> weight{}, weight_per_note{};
  for (std::size_t k = 0; k < kReachScales; ++k) {
    const std::size_t w = kReachEvents[k];
    r_hi[k] = sums(std::min(E, e + w + 1)), r_lo[k] = sums(e > w ? e - w : 0);
    const double around = r_hi[k][row_] - r_lo[k][row_] - (r_after[row_] - r_at[row_]);
    if (around <= 0) continue;
    weight[k] = model_->hand().phrase_reach_cost[k];
    weight_per_note[k] = weight[k] * (1.0 / around);
  }
  auto price_key = [&](std::size_t key) {
    const std::uint32_t own = r_after[key] - r_at[key];
    double p = 0.0;
    for (std::size_t k = 0; k < kReachScales; ++k) {
      const auto reached = static_cast<std::int32_t>(r_hi[k][key] - r_lo[k][key] - own);
      p += weight[k] - weight_per_note[k] * reached;
    }
    price[key] = p;
  };
  if (t.proto_reach_keys.empty()) {
    for (std::size_t key = 0; key < row_; ++key) price_key(key);
  } else {  // the event's options use a few of the keys: only their bits are visited
    for (std::uint64_t keys = t.proto_reach_keys[t.proto[e]]; keys; keys &= keys - 1)
      price_key(static_cast<std::size_t>(std::countr_zero(keys)));
  }
  row_event_[e % kRows] = e;
  return price;
}

void commit(Plan& plan, const EventTable& table, std::size_t e, const Option& o, double extra_cost) {
  const auto& ev = table.events[e];
  const double share = (o.cost + extra_cost) / static_cast<double>(ev.size());
  for (std::size_t k = 0; k < ev.size(); ++k) {
    NoteFingering& f = plan.notes[ev[k]];
    const std::size_t kk = std::min<std::size_t>(k, static_cast<std::size_t>(o.v.n - 1));  // > 6 notes: doubled
    f.string = o.v.string[kk];
    f.fret = o.v.fret[kk];
    f.finger = o.fing.finger[kk];
    f.hand_position = o.c;
    f.barre = o.fing.barre && f.finger == 1;
    f.cost = share;
  }
}

void warn_if_impossible(Plan& plan, const Score& score, const EventTable& table, std::size_t e, const Option& o,
                        const HandModel& hand) {
  const bool too_many = table.events[e].size() > static_cast<std::size_t>(kMaxChord);
  if (o.cost < hand.large_cost && !too_many) return;
  const Unplayable why = too_many ? Unplayable::kStrings : unplayable_reason(o.v);
  for (std::size_t idx : table.events[e]) plan.notes[idx].unplayable = why;
  plan.warnings.push_back(unplayable_warning(score, table.events[e], why));
}

}  // namespace gtr::fingering::detail
