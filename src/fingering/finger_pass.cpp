#include "finger_pass.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <limits>
#include <map>

namespace gtr::fingering {

namespace detail {

namespace {

using namespace finger_pass;

int fret_band(int fret) { return fret <= 4 ? 0 : fret <= 8 ? 1 : fret <= 12 ? 2 : 3; }

// Where each finger is after a shape, what the next shape's features read.
struct PassState {
  std::array<std::int16_t, kFingers> spot{-1, -1, -1, -1};       // the last shape's, -1 = not in it
  std::array<std::int16_t, kFingers> last_spot{-1, -1, -1, -1};  // each finger's last press, any shape
  std::array<double, kFingers> last_press_s{-1e300, -1e300, -1e300, -1e300};
  int position = 0;         // 0: no shape yet
  double start_s = -1e300;  // the last shape's first onset
};

// Adds the features of fingering `f` of shape `s` that do not depend on the shape before to add(index).
template <class Add>
void own_features(const HeldShape& s, const ShapeFingers& f, Add&& add) {
  const int p = f.position;
  for (int k = 0; k < s.n; ++k) {
    const auto ks = static_cast<std::size_t>(k);
    const int fi = f[ks], fret = s.fret[ks], str = s.string[ks];
    add(kFingerBand + (fi - 1) * 4 + fret_band(fret));
    add(kFingerString + (fi - 1) * 6 + str - 1);
    add(kFingerOffset + (fi - 1) * 5 + std::clamp(fret - (p + fi - 1), -2, 2) + 2);
  }
  if (s.n > 1) {
    bool barre = false;
    for (int a = 0; a < s.n; ++a)
      for (int b = 0; b < s.n; ++b) {
        const auto as = static_cast<std::size_t>(a), bs = static_cast<std::size_t>(b);
        if (a != b && f[as] == f[bs]) barre = true;
        if (f[as] >= f[bs]) continue;
        const int d = s.fret[bs] - s.fret[as], di = f[bs] - f[as];
        add(kPairStretch + std::clamp(d - di, -3, 2) + 3);
        if (d == 0) add(kSameFretOrder + (s.string[as] > s.string[bs] ? 1 : 0));
      }
    if (barre) add(kBarre);
  }
  add(kPositionBand + fret_band(std::max(p, 1)));
}

// ... and those after state `prev`: of the hand's shift to position p,
template <class Add>
void shift_features(const HeldShape& s, int p, const PassState& prev, Add&& add) {
  if (prev.position == 0) return;
  const int shift = std::abs(p - prev.position);
  add(kShift + std::min(shift, 5));
  if (shift > 0 && s.start_s - prev.start_s < 0.2) add(kQuickShift);
}

// ... and of a note at spot `here` on finger fi, when `holders` of the fingers held that spot in
// `prev` (holders_of: the same for every finger, so counted once per note).
int holders_of(std::int16_t here, const PassState& prev) {
  int holders = 0;  // counted without a branch per finger: which fingers hold the spot varies at random
  for (std::size_t j = 0; j < kFingers; ++j) holders += prev.spot[j] == here;
  return holders;
}
template <class Add>
void note_features(std::int16_t here, int holders, int fi, const PassState& prev, Add&& add) {
  if (prev.position == 0) return;
  const std::int16_t was = prev.spot[static_cast<std::size_t>(fi - 1)];
  if (was >= 0) {
    if (was == here)
      add(kKeep);
    else if ((was >> 5) == (here >> 5))
      add(kSlide);
    else if ((was & 31) == (here & 31))
      add(kAcross);
    else
      add(kMove);
  }
  for (int swaps = holders - (was == here); swaps > 0; --swaps) add(kSwap);  // other fingers on the spot
}
// ... of note k of the shape on finger fi.
template <class Add>
void note_features(const HeldShape& s, int k, int fi, const PassState& prev, Add&& add) {
  const auto ks = static_cast<std::size_t>(k);
  const std::int16_t here = spot_code(s.string[ks], s.fret[ks]);
  note_features(here, holders_of(here, prev), fi, prev, add);
}

template <class Add>
void shape_features(const HeldShape& s, const ShapeFingers& f, const PassState& prev, Add&& add) {
  own_features(s, f, add);
  shift_features(s, f.position, prev, add);
  for (int k = 0; k < s.n; ++k) note_features(s, k, f[static_cast<std::size_t>(k)], prev, add);
}

// What the hands' reach charges for fingering `f`: each finger's stretch from its rest to its fret
// in the board's real geometry (the optimiser's own price).
double reach_cost(const CostModel& model, const HeldShape& s, const ShapeFingers& f) {
  double cost = 0.0;
  const int p = std::clamp(f.position, 1, model.positions());
  for (int k = 0; k < s.n; ++k) {
    const auto ks = static_cast<std::size_t>(k);
    cost += model.finger_cost(f[ks], p, s.string[ks], s.fret[ks]);
  }
  return cost;
}

// ... and the hands' time limits, after `prev`: the shift to position f.position,
double shift_time_cost(const CostModel& model, const HeldShape& s, int position, const PassState& prev) {
  const int p = std::clamp(position, 1, model.positions());
  if (prev.position <= 0 || p == prev.position) return 0.0;
  return model.too_fast_price(
      model.shift_lacking_s(std::clamp(prev.position, 1, model.positions()), 0.5f, p, 0.5f, s.start_s - prev.start_s));
}

// ... and finger fi reaching note k's spot from its last press.
double note_time_cost(const CostModel& model, const HeldShape& s, int k, int fi, const PassState& prev) {
  const auto ks = static_cast<std::size_t>(k);
  const auto i = static_cast<std::size_t>(fi - 1);
  return model.finger_too_fast(prev.last_spot[i], spot_code(s.string[ks], s.fret[ks]),
                               s.first_s[ks] - prev.last_press_s[i]);
}

PassState after(const HeldShape& s, const ShapeFingers& f, const PassState& prev) {
  PassState next = prev;
  next.spot = {-1, -1, -1, -1};
  for (int k = 0; k < s.n; ++k) {
    const auto ks = static_cast<std::size_t>(k);
    const auto fi = static_cast<std::size_t>(f[ks] - 1);
    next.spot[fi] = spot_code(s.string[ks], s.fret[ks]);
    next.last_spot[fi] = next.spot[fi];
    next.last_press_s[fi] = s.last_s[ks];  // the finger is needed there until its last note
  }
  next.position = f.position;
  next.start_s = s.start_s;
  return next;
}

}  // namespace

std::vector<HeldShape> held_shapes(const Score& score, const Plan& plan,
                                   const std::vector<std::vector<std::size_t>>& events, double held_shape_s) {
  std::vector<HeldShape> out;
  HeldShape cur;
  auto close = [&] {
    if (cur.n > 0) out.push_back(std::move(cur));
    cur = HeldShape{};
  };
  for (const auto& ev : events) {
    // The event's stopped notes by string.
    std::array<int, kStrings + 1> fret_on{};
    bool doubled = false;
    int stopped = 0;
    for (std::size_t i : ev) {
      const NoteFingering& nf = plan.notes[i];
      if (nf.fret <= 0 || nf.string < 1 || nf.string > kStrings) continue;
      int& fo = fret_on[static_cast<std::size_t>(nf.string)];
      if (fo != 0 && fo != nf.fret) doubled = true;
      if (fo == 0) ++stopped;
      fo = nf.fret;
    }
    // An open string where the shape stops one: that finger has lifted, the shape is let go.
    for (std::size_t i : ev) {
      const NoteFingering& nf = plan.notes[i];
      if (nf.fret != 0) continue;
      for (int k = 0; k < cur.n; ++k)
        if (cur.string[static_cast<std::size_t>(k)] == nf.string) {
          close();
          break;
        }
    }
    if (stopped == 0) continue;  // other open strings need no finger and leave the shape held
    const double onset = score.notes[ev.front()].onset_s;
    auto fits = [&](const HeldShape& s) {
      int n = s.n, lo = 99, hi = 0;
      for (int k = 0; k < s.n; ++k)
        lo = std::min<int>(lo, s.fret[static_cast<std::size_t>(k)]),
        hi = std::max<int>(hi, s.fret[static_cast<std::size_t>(k)]);
      for (int str = 1; str <= kStrings; ++str) {
        const int f = fret_on[static_cast<std::size_t>(str)];
        if (f == 0) continue;
        bool on = false;
        for (int k = 0; k < s.n; ++k)
          if (s.string[static_cast<std::size_t>(k)] == str) {
            if (s.fret[static_cast<std::size_t>(k)] != f) return false;
            on = true;
          }
        if (!on) ++n;
        lo = std::min(lo, f), hi = std::max(hi, f);
      }
      return n <= kFingers && hi - lo <= 3;
    };
    const bool alone_fits = !doubled && fits(HeldShape{});
    if (!alone_fits) {  // no hand shape holds it: in no shape, the plan's fingers stay
      close();
      continue;
    }
    if (cur.n > 0 && !(fits(cur) && onset - cur.start_s <= held_shape_s)) close();
    if (cur.n == 0) {
      cur.start_s = onset;
      cur.notes.reserve(kFingers);  // one allocation for the shape's spots, not one per doubling
    }
    for (std::size_t i : ev) {
      const NoteFingering& nf = plan.notes[i];
      if (nf.fret <= 0 || nf.string < 1 || nf.string > kStrings) continue;
      int k = 0;
      while (k < cur.n && cur.string[static_cast<std::size_t>(k)] != nf.string) ++k;
      const auto ks = static_cast<std::size_t>(k);
      if (k == cur.n) {
        ++cur.n;
        cur.string[ks] = static_cast<std::int8_t>(nf.string);
        cur.fret[ks] = static_cast<std::int8_t>(nf.fret);
        cur.first_s[ks] = score.notes[i].onset_s;
        cur.last_s[ks] = score.notes[i].onset_s;
        cur.planned[ks] = static_cast<std::int8_t>(nf.finger);
        cur.notes.emplace_back();
      } else if (cur.planned[ks] != nf.finger) {
        cur.planned[ks] = 0;
      }
      cur.notes[ks].push_back(i);
      cur.last_s[ks] = score.notes[i].onset_s;
    }
  }
  close();
  return out;
}

void shape_fingerings(const HeldShape& s, std::vector<ShapeFingers>& out) {
  out.clear();
  const int n = s.n;
  // Each hand position that leaves every finger within a fret of its rest (c + finger - 1), or the
  // one the fingers imply when none does (a stretch).
  auto with_positions = [&](ShapeFingers f) {
    int lo = 1, hi = 1 << 20, implied = 1 << 20;
    for (int k = 0; k < n; ++k) {
      const int rest_c = s.fret[static_cast<std::size_t>(k)] - f[static_cast<std::size_t>(k)] + 1;
      lo = std::max(lo, rest_c - 1), hi = std::min(hi, rest_c + 1), implied = std::min(implied, rest_c);
    }
    if (lo > hi) {
      f.position = std::max(1, implied);
      out.push_back(f);
      return;
    }
    for (int c = lo; c <= hi; ++c) {
      f.position = c;
      out.push_back(f);
    }
  };
  auto ordered = [&](const ShapeFingers& f) {
    for (int a = 0; a < n; ++a)
      for (int b = 0; b < n; ++b) {
        const auto as = static_cast<std::size_t>(a), bs = static_cast<std::size_t>(b);
        if (f[as] >= f[bs]) continue;
        const int d = s.fret[bs] - s.fret[as];
        if (d < 0 || d > f[bs] - f[as] + 2) return false;
      }
    return true;
  };
  // One finger per spot: every injective choice of fingers in the hand's order.
  ShapeFingers f{};
  auto pick = [&](auto&& self, int k, unsigned used) -> void {
    if (k == n) {
      if (ordered(f)) with_positions(f);
      return;
    }
    for (int i = 1; i <= kFingers; ++i) {
      if (used & (1u << i)) continue;
      f[static_cast<std::size_t>(k)] = static_cast<std::int8_t>(i);
      self(self, k + 1, used | (1u << i));
    }
  };
  pick(pick, 0, 0u);
  // A barre: the index across the spots of the lowest fret, the others on the fingers above.
  int fmin = 99, at_min = 0;
  for (int k = 0; k < n; ++k) fmin = std::min<int>(fmin, s.fret[static_cast<std::size_t>(k)]);
  for (int k = 0; k < n; ++k) at_min += s.fret[static_cast<std::size_t>(k)] == fmin;
  if (at_min >= 2) {
    std::array<int, kFingers> rest{};
    std::size_t n_rest = 0;
    for (int k = 0; k < n; ++k)
      if (s.fret[static_cast<std::size_t>(k)] == fmin)
        f[static_cast<std::size_t>(k)] = 1;
      else
        rest[n_rest++] = k;
    auto pick_rest = [&](auto&& self, std::size_t j, unsigned used) -> void {
      if (j == n_rest) {
        if (ordered(f)) with_positions(f);
        return;
      }
      for (int i = 2; i <= kFingers; ++i) {
        if (used & (1u << i)) continue;
        f[static_cast<std::size_t>(rest[j])] = static_cast<std::int8_t>(i);
        self(self, j + 1, used | (1u << i));
      }
    };
    pick_rest(pick_rest, 0, 0u);
  }
  // The plan's own fingers, when they are one fingering of the whole shape.
  ShapeFingers planned{};
  bool whole = true;
  for (int k = 0; k < n; ++k) {
    planned[static_cast<std::size_t>(k)] = s.planned[static_cast<std::size_t>(k)];
    if (s.planned[static_cast<std::size_t>(k)] < 1 || s.planned[static_cast<std::size_t>(k)] > kFingers) whole = false;
  }
  if (whole && std::none_of(out.begin(), out.end(), [&](const ShapeFingers& o) { return o.finger == planned.finger; }))
    with_positions(planned);
  if (out.empty()) {  // never for a shape held_shapes makes; kept total anyway
    // Over the whole array, not up to n: GCC 12 (-O3 under TSan) misreads the shorter loop as
    // writing past it (-Wstringop-overflow).
    for (std::size_t k = 0; k < planned.finger.size(); ++k)
      if (static_cast<int>(k) < n) planned[k] = static_cast<std::int8_t>(k + 1);
    with_positions(planned);
  }
}

std::vector<ShapeFingers> finger_shapes(const std::vector<HeldShape>& shapes, const CostModel& model,
                                        const FingerPassOptions& options, const ShapeAdjust& adjust,
                                        std::vector<double>* phi) {
  struct Hyp {
    double cost;
    PassState state;
    std::uint32_t back;  // index into the previous shape's kept hypotheses
    ShapeFingers fingers;
  };
  // What the way back needs of a kept hypothesis, every shape's in one array.
  struct Trail {
    std::uint32_t back;
    ShapeFingers fingers;
  };
  const std::size_t beam = static_cast<std::size_t>(std::max(1, options.beam));
  std::vector<Trail> trail;
  std::vector<std::size_t> trail_start(shapes.size());
  struct Step {  // a way into the shape, before its state is worked out
    double cost;
    std::uint32_t back, cand;
  };
  // The shift's part of a way's cost after a hypothesis, per hand position: its time cost and the
  // weights of its features, added in the order shift_features gives them; +0.0 where it gives
  // fewer than two. (Every way's cost is a sum from the first hypothesis's +0.0, never -0.0, so
  // adding +0.0 leaves it as it is, and each way adds both without a loop.)
  struct ShiftPart {
    double time;
    std::array<double, 2> weight;
  };
  // Pieces repeat their hand shapes: a shape's ways, and what each costs whatever came before
  // (reach and own features, before `adjust`), are worked out once per distinct shape (its spots
  // and the plan's fingers, all that they read).
  struct Ways {
    std::vector<ShapeFingers> ways;
    std::vector<double> own;
    std::array<unsigned, kFingers> fingers_of{};  // per note, bit fi: some way puts it on finger fi
    int lowest = 0, highest = 0;                  // the ways' hand positions
  };
  std::vector<Ways> known;
  std::map<std::array<std::int8_t, 3 * kFingers + 1>, std::uint32_t> known_of;
  auto ways_of = [&](const HeldShape& s) -> const Ways& {
    std::array<std::int8_t, 3 * kFingers + 1> key{};
    key[0] = static_cast<std::int8_t>(s.n);
    for (std::size_t k = 0; k < static_cast<std::size_t>(s.n); ++k)
      key[1 + 3 * k] = s.string[k], key[2 + 3 * k] = s.fret[k], key[3 + 3 * k] = s.planned[k];
    const auto [it, fresh] = known_of.try_emplace(key, static_cast<std::uint32_t>(known.size()));
    if (!fresh) return known[it->second];
    Ways& w = known.emplace_back();
    shape_fingerings(s, w.ways);
    w.own.resize(w.ways.size());
    w.lowest = w.highest = w.ways[0].position;
    for (std::size_t c = 0; c < w.ways.size(); ++c) {
      const ShapeFingers& f = w.ways[c];
      for (int k = 0; k < s.n; ++k) w.fingers_of[static_cast<std::size_t>(k)] |= 1u << f[static_cast<std::size_t>(k)];
      double cost = reach_cost(model, s, f);
      own_features(s, f, [&](int k) { cost += options.weights[static_cast<std::size_t>(k)]; });
      w.own[c] = cost;
      w.lowest = std::min(w.lowest, f.position), w.highest = std::max(w.highest, f.position);
    }
    return w;
  };
  std::vector<Hyp> prev{Hyp{0.0, PassState{}, 0, ShapeFingers{}}}, keep;
  std::vector<Step> next;
  std::vector<double> own;
  std::vector<std::array<std::array<double, kFingers>, kFingers>> note_cost;  // [hypothesis][note][finger - 1]
  std::vector<ShiftPart> shift_part;                                          // [hypothesis][position - lowest]
  for (std::size_t si = 0; si < shapes.size(); ++si) {
    const HeldShape& s = shapes[si];
    const Ways& shape_ways = ways_of(s);
    const std::vector<ShapeFingers>& ways = shape_ways.ways;
    const std::array<unsigned, kFingers>& fingers_of = shape_ways.fingers_of;
    const int lowest = shape_ways.lowest, highest = shape_ways.highest;
    own = shape_ways.own;
    if (adjust)
      for (std::size_t c = 0; c < own.size(); ++c) own[c] += adjust(si, ways[c]);
    // What each note costs on each finger after each hypothesis (its time and its move), and what
    // the shift to each of the ways' positions costs: once per hypothesis, not once per way.
    const auto positions = static_cast<std::size_t>(highest - lowest + 1);
    note_cost.resize(prev.size());
    shift_part.resize(prev.size() * positions);
    for (std::size_t h = 0; h < prev.size(); ++h) {
      const PassState& st = prev[h].state;
      for (int k = 0; k < s.n; ++k) {
        const auto ks = static_cast<std::size_t>(k);
        const std::int16_t here = spot_code(s.string[ks], s.fret[ks]);
        const int holders = holders_of(here, st);
        for (int fi = 1; fi <= kFingers; ++fi) {
          if (!(fingers_of[ks] & (1u << fi))) continue;
          double cost = note_time_cost(model, s, k, fi, st);
          note_features(here, holders, fi, st, [&](int j) { cost += options.weights[static_cast<std::size_t>(j)]; });
          note_cost[h][ks][static_cast<std::size_t>(fi - 1)] = cost;
        }
      }
      for (int p = lowest; p <= highest; ++p) {
        ShiftPart& part = shift_part[h * positions + static_cast<std::size_t>(p - lowest)];
        part.time = shift_time_cost(model, s, p, st);
        part.weight = {0.0, 0.0};
        std::size_t adds = 0;
        shift_features(s, p, st, [&](int k) { part.weight[adds++] = options.weights[static_cast<std::size_t>(k)]; });
      }
    }
    // Where the fingers stand after a way of the shape depends on the way alone (not on the
    // hypothesis before it), and the beam keeps one hypothesis per such state: each way needs only
    // its cheapest way in (ties to the earliest hypothesis).
    next.clear();
    for (std::uint32_t c = 0; c < ways.size(); ++c) {
      if (!std::isfinite(own[c])) continue;
      const ShapeFingers& f = ways[c];
      const auto p = static_cast<std::size_t>(f.position - lowest);
      Step best{std::numeric_limits<double>::infinity(), 0, c};
      for (std::uint32_t h = 0; h < prev.size(); ++h) {
        const ShiftPart& part = shift_part[h * positions + p];
        double cost = prev[h].cost + own[c] + part.time + part.weight[0] + part.weight[1];
        for (int k = 0; k < s.n; ++k)
          cost += note_cost[h][static_cast<std::size_t>(k)][f[static_cast<std::size_t>(k)] - 1];
        if (cost < best.cost) best.cost = cost, best.back = h;
      }
      if (std::isfinite(best.cost)) next.push_back(best);
    }
    if (next.empty()) {  // every way was ruled out: the first stays, at no price
      for (std::uint32_t h = 0; h < prev.size(); ++h) next.push_back(Step{prev[h].cost, h, 0});
    }
    // The ways cheapest first, ties by hypothesis then way (the order a stable sort of every
    // (hypothesis, way) pair gives).
    std::sort(next.begin(), next.end(), [](const Step& x, const Step& y) {
      if (x.cost != y.cost) return x.cost < y.cost;
      return x.back != y.back ? x.back < y.back : x.cand < y.cand;
    });
    keep.clear();
    for (const Step& hyp : next) {
      const PassState st = after(s, ways[hyp.cand], prev[hyp.back].state);
      bool same = false;  // one hypothesis per way the fingers stand after the shape
      const auto spots = std::bit_cast<std::uint64_t>(st.spot);  // the four spots compared at once
      for (const Hyp& k : keep)
        if (std::bit_cast<std::uint64_t>(k.state.spot) == spots && k.state.position == st.position) same = true;
      if (same) continue;
      keep.push_back(Hyp{hyp.cost, st, hyp.back, ways[hyp.cand]});
      if (keep.size() >= beam) break;
    }
    trail_start[si] = trail.size();
    for (const Hyp& k : keep) trail.push_back(Trail{k.back, k.fingers});
    std::swap(prev, keep);
  }
  // Back along the best hypothesis.
  std::vector<ShapeFingers> chosen(shapes.size());
  std::uint32_t h = 0;
  for (std::size_t si = shapes.size(); si-- > 0;) {
    const Trail& t = trail[trail_start[si] + h];
    chosen[si] = t.fingers;
    h = t.back;
  }
  if (phi) {
    phi->assign(kWeights, 0.0);
    PassState st;
    for (std::size_t si = 0; si < shapes.size(); ++si) {
      shape_features(shapes[si], chosen[si], st, [&](int k) { (*phi)[static_cast<std::size_t>(k)] += 1.0; });
      st = after(shapes[si], chosen[si], st);
    }
  }
  return chosen;
}

void apply_fingers(const std::vector<HeldShape>& shapes, const std::vector<ShapeFingers>& fingers, Plan& plan) {
  for (std::size_t si = 0; si < shapes.size(); ++si) {
    const HeldShape& s = shapes[si];
    const ShapeFingers& f = fingers[si];
    const int p = std::max(1, f.position);
    int index_spots = 0;
    for (int k = 0; k < s.n; ++k) index_spots += f[static_cast<std::size_t>(k)] == 1;
    for (int k = 0; k < s.n; ++k)
      for (std::size_t i : s.notes[static_cast<std::size_t>(k)]) {
        NoteFingering& nf = plan.notes[i];
        nf.finger = f[static_cast<std::size_t>(k)];
        nf.hand_position = p;
        nf.barre = nf.finger == 1 && index_spots >= 2;
      }
  }
}

void assign_fingers(const Score& score, Plan& plan, const std::vector<std::vector<std::size_t>>& events,
                    const CostModel& model, const HandrixOptions& options, const std::vector<std::int8_t>* kept) {
  if (!options.finger_pass.enabled) return;
  const auto shapes = held_shapes(score, plan, events, options.finger_pass.held_shape_s);
  ShapeAdjust adjust;
  if (kept) {
    // A way that moves a kept finger costs an impossible assignment's price per such note (not
    // +inf: a shape whose kept fingers no way holds still gets one).
    const double price = options.hand.large_cost;
    adjust = [&shapes, kept, price](std::size_t si, const ShapeFingers& f) {
      double cost = 0.0;
      const HeldShape& s = shapes[si];
      for (int k = 0; k < s.n; ++k)
        for (std::size_t i : s.notes[static_cast<std::size_t>(k)])
          if ((*kept)[i] > 0 && (*kept)[i] != f[static_cast<std::size_t>(k)]) cost += price;
      return cost;
    };
  } else if (!options.avoid.empty()) {
    std::multimap<std::size_t, const AvoidedFingering*> by_note;
    for (const AvoidedFingering& a : options.avoid) by_note.emplace(a.note, &a);
    const double price = options.hand.avoid_cost;
    adjust = [&shapes, by_note, price](std::size_t si, const ShapeFingers& f) {
      double cost = 0.0;
      const HeldShape& s = shapes[si];
      for (int k = 0; k < s.n; ++k)
        for (std::size_t i : s.notes[static_cast<std::size_t>(k)]) {
          auto [lo, hi] = by_note.equal_range(i);
          for (auto it = lo; it != hi; ++it)
            if (it->second->string == s.string[static_cast<std::size_t>(k)] &&
                it->second->fret == s.fret[static_cast<std::size_t>(k)] &&
                it->second->finger == f[static_cast<std::size_t>(k)])
              cost += price;
        }
      return cost;
    };
  }
  apply_fingers(shapes, finger_shapes(shapes, model, options.finger_pass, adjust), plan);
  if (kept)
    for (std::size_t i = 0; i < plan.notes.size(); ++i)
      if ((*kept)[i] > 0 && plan.notes[i].fret > 0) plan.notes[i].finger = (*kept)[i];
}

}  // namespace detail

}  // namespace gtr::fingering
