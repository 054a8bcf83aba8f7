// SolveMemo's maps (arm_ik.h): solves looked up by the bits of their inputs. Private to src/ik.
#pragma once

#include <algorithm>
#include <array>
#include <bit>
#include <cstddef>
#include <cstdint>
#include <mutex>
#include <optional>
#include <unordered_map>

#include "gtr/ik/arm_ik.h"

namespace gtr::ik {

// The bits of the values a solve reads, in order (the same bits: the same solve).
template <std::size_t N>
struct MemoKey {
  std::array<std::uint64_t, N> w{};
  std::size_t n = 0;
  void word(std::uint64_t v) { w[n++] = v; }
  void add(double v) { word(std::bit_cast<std::uint64_t>(v)); }
  void add(const glm::dvec3& v) { add(v.x), add(v.y), add(v.z); }
  void add(const glm::dmat3& m) {
    for (int c = 0; c < 3; ++c) add(m[c]);
  }
  bool operator==(const MemoKey& o) const { return w == o.w; }
};

struct MemoKeyHash {
  template <std::size_t N>
  std::size_t operator()(const MemoKey<N>& k) const {
    std::uint64_t h = 1469598103934665603ull;  // FNV-1a over the words
    for (const std::uint64_t v : k.w) h = (h ^ v) * 1099511628211ull;
    return static_cast<std::size_t>(h ^ (h >> 29));
  }
};

// What ArmIkJob::Run reads of the job (all but the skeleton, the pose it writes and the result).
inline constexpr std::size_t kJobWords = 1 + 9 + 3 + 3 + 11 * kFingers + 5;
template <std::size_t N>
void add_job(MemoKey<N>& k, const ArmIkJob& job) {
  k.word(static_cast<std::uint64_t>(job.side));
  k.add(job.hand_rotation_world);
  k.add(job.wrist_world.mm);
  k.add(job.elbow_hint_world);
  for (const FingerTarget& ft : job.fingers) {
    k.word(static_cast<std::uint64_t>(ft.goal));
    k.add(ft.tip_world.mm);
    k.word(ft.flat);
    k.add(ft.line_dir_world);
    k.add(ft.weight);
    k.word(ft.fixed_plane);
    k.add(ft.plane_abduction_rad);
  }
  k.word(static_cast<std::uint64_t>(job.solver));
  k.add(job.tolerance_mm), k.add(job.reach_tolerance_mm);
  k.word(static_cast<std::uint64_t>(job.finger_iterations));
  k.word(static_cast<std::uint64_t>(job.palm_iterations));
}

// One kind of solve: emptied when full (a stream's solves are of the window around the playhead).
template <std::size_t N, typename Value>
class MemoMap {
 public:
  explicit MemoMap(std::size_t capacity) : capacity_(std::max<std::size_t>(1, capacity)) {}
  std::optional<Value> find(const MemoKey<N>& k) {
    std::lock_guard lock(m_);
    const auto it = map_.find(k);
    if (it == map_.end()) return ++misses_, std::nullopt;
    ++hits_;
    return it->second;
  }
  void put(const MemoKey<N>& k, const Value& v) {
    std::lock_guard lock(m_);
    if (map_.size() >= capacity_) map_.clear();
    map_.emplace(k, v);
  }
  std::size_t hits() const {
    std::lock_guard lock(m_);
    return hits_;
  }
  std::size_t misses() const {
    std::lock_guard lock(m_);
    return misses_;
  }

 private:
  std::size_t capacity_;
  mutable std::mutex m_;
  std::unordered_map<MemoKey<N>, Value, MemoKeyHash> map_;
  std::size_t hits_ = 0, misses_ = 0;
};

struct SolveMemo::Impl {
  explicit Impl(std::size_t capacity) : runs(capacity), placements(capacity / 4) {}
  // ArmIkJob::Run: the job, the chest's angles and the shoulder (the skeleton's part the arm reads
  // first) -> the result and the arm's joints it wrote.
  static constexpr std::size_t kRunWords = kJobWords + 3 + 3;
  struct Run {
    ArmSolve solve;
    std::array<std::array<double, 3>, kArmJoints> joints{};
  };
  MemoMap<kRunWords, Run> runs;
  // The palm planner's fretting placement (palm.cpp): the job, the schedule's hand rotation, which
  // fingers are new, the board's frame and the largest palm turn -> the turn and the solve.
  static constexpr std::size_t kPlacementWords = kJobWords + 9 + 1 + 9 + 1;
  struct Placement {
    glm::dvec2 turn{0.0};
    ArmSolve solve;
  };
  MemoMap<kPlacementWords, Placement> placements;
};

}  // namespace gtr::ik
