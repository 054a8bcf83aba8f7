// A track of minimum-jerk moves keyed by time, the one lookup of the motion's schedules (the hand's
// shifts, the palm's corrections, the fingers' joint-space moves): key k moves a value from
// `from` at t0 to `to` at t1 along the minimum-jerk profile (gtr/core/hand_limits.h); the keys are
// added in order of t0 and the key in force at t is the last that started by then. Plain data,
// const queries from any thread.
#pragma once

#include <algorithm>
#include <array>
#include <cstddef>
#include <vector>

#include "gtr/core/hand_limits.h"

namespace gtr::ik {

// a + (b - a) s, component by component (the interpolation every track uses).
template <class V>
V interpolate(const V& a, const V& b, double s) {
  return a + (b - a) * s;
}
template <std::size_t N>
std::array<double, N> interpolate(const std::array<double, N>& a, const std::array<double, N>& b, double s) {
  std::array<double, N> out{};
  for (std::size_t k = 0; k < N; ++k) out[k] = a[k] + (b[k] - a[k]) * s;
  return out;
}

template <class V>
struct MinJerkKey {
  double t0 = 0.0, t1 = 0.0;  // minimum jerk from `from` at t0 to `to` at t1
  V from{}, to{};
  // How far along the move is at t: 0 before t0, 1 from t1 on (and for a key of no duration).
  double progress(double t) const { return t1 > t0 ? min_jerk((t - t0) / (t1 - t0)) : 1.0; }
  V at(double t) const { return interpolate(from, to, progress(t)); }
};

template <class V>
class MinJerkTrack {
 public:
  using Key = MinJerkKey<V>;
  using const_iterator = typename std::vector<Key>::const_iterator;

  void add(const Key& k) { keys_.push_back(k); }  // t0 not before the last key's
  bool empty() const { return keys_.empty(); }
  const Key& front() const { return keys_.front(); }
  const Key& back() const { return keys_.back(); }
  const std::vector<Key>& keys() const { return keys_; }

  // The first key starting after t.
  const_iterator after(double t) const {
    return std::upper_bound(keys_.begin(), keys_.end(), t, [](double v, const Key& k) { return v < k.t0; });
  }
  // The key in force at t (the last that starts at or before t); null before the first.
  const Key* key_at(double t) const {
    const auto it = after(t);
    return it == keys_.begin() ? nullptr : &*(it - 1);
  }
  // The value at t: on the key in force (its end value once it has ended), `before` before the first.
  V at(double t, const V& before) const {
    const Key* k = key_at(t);
    return k ? k->at(t) : before;
  }

 private:
  std::vector<Key> keys_;
};

}  // namespace gtr::ik
