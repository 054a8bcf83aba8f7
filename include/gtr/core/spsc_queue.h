// A bounded single-producer single-consumer lock-free FIFO of small trivially copyable values
// (SoundEvents to the audio thread, MIDI messages from RtMidi's thread).
//
// Threads: construct on any thread (the only allocation). After that exactly one thread may call
// `push` and exactly one (other) thread may call `pop`; `size_approx`/`capacity` from any thread.
// `push` and `pop` never block, never allocate, never throw: they return false when full / empty.
#pragma once

#include <atomic>
#include <cstddef>
#include <memory>
#include <new>
#include <type_traits>

namespace gtr {

template <typename T>
class SpscQueue {
  static_assert(std::is_trivially_copyable_v<T>, "the audio thread copies items; keep them plain");

 public:
  // Holds at least `min_capacity` items (rounded up to a power of two).
  explicit SpscQueue(std::size_t min_capacity);

  SpscQueue(const SpscQueue&) = delete;
  SpscQueue& operator=(const SpscQueue&) = delete;

  // Producer thread only. False (and nothing stored) when the queue is full.
  bool push(const T& item) noexcept;
  // Consumer thread only. False (and `out` untouched) when the queue is empty.
  bool pop(T& out) noexcept;

  // Any thread; exact only when both sides are idle.
  std::size_t size_approx() const noexcept;
  std::size_t capacity() const noexcept { return mask_ + 1; }

  //==============================================================================================
  //  implementation detail
  //==============================================================================================
 private:
  static constexpr std::size_t kCacheLine = 64;

  static std::size_t round_up_pow2(std::size_t n) {
    std::size_t p = 2;
    while (p < n) p <<= 1;
    return p;
  }

  std::size_t mask_;
  std::unique_ptr<T[]> items_;
  // Head and tail are free-running counters on separate cache lines so the two threads do not
  // false-share; the index is counter & mask_.
  alignas(kCacheLine) std::atomic<std::size_t> head_{0};  // next slot to read (consumer writes)
  alignas(kCacheLine) std::atomic<std::size_t> tail_{0};  // next slot to write (producer writes)
  alignas(kCacheLine) std::size_t cached_head_ = 0;       // producer's last view of head_
  alignas(kCacheLine) std::size_t cached_tail_ = 0;       // consumer's last view of tail_
};

template <typename T>
SpscQueue<T>::SpscQueue(std::size_t min_capacity)
    : mask_(round_up_pow2(min_capacity) - 1), items_(new T[mask_ + 1]()) {}

template <typename T>
bool SpscQueue<T>::push(const T& item) noexcept {
  const std::size_t tail = tail_.load(std::memory_order_relaxed);
  if (tail - cached_head_ > mask_) {
    cached_head_ = head_.load(std::memory_order_acquire);
    if (tail - cached_head_ > mask_) return false;
  }
  items_[tail & mask_] = item;
  tail_.store(tail + 1, std::memory_order_release);  // publishes the item
  return true;
}

template <typename T>
bool SpscQueue<T>::pop(T& out) noexcept {
  const std::size_t head = head_.load(std::memory_order_relaxed);
  if (head == cached_tail_) {
    cached_tail_ = tail_.load(std::memory_order_acquire);
    if (head == cached_tail_) return false;
  }
  out = items_[head & mask_];
  head_.store(head + 1, std::memory_order_release);  // frees the slot for the producer
  return true;
}

template <typename T>
std::size_t SpscQueue<T>::size_approx() const noexcept {
  return tail_.load(std::memory_order_acquire) - head_.load(std::memory_order_acquire);
}

}  // namespace gtr
