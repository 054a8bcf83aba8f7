// JACK2 runs a client's process thread with asynchronous cancellation and pthread_cancel()s it when
// the client is deactivated or closed, wherever it is. This plays that against a callback: a thread
// set up like JACK's calls it over and over and is cancelled at a different moment each trial;
// every time it must end cancelled, the program still running (a cancel landing in a frame with an
// exception table ends it with std::terminate).
#pragma once

#include <pthread.h>

#include <atomic>
#include <chrono>
#include <memory>
#include <thread>

namespace gtr::test {

template <typename State>
struct JackLikeThread {
  void (*call)(State*);
  State* state;
  std::atomic<long> calls{0};
  static void* run(void* p) {
    auto* t = static_cast<JackLikeThread*>(p);
    ::pthread_setcanceltype(PTHREAD_CANCEL_ASYNCHRONOUS, nullptr);  // as JACK2's JackPosixThread
    for (;;) {
      t->call(t->state);
      t->calls.fetch_add(1, std::memory_order_relaxed);
    }
  }
};

// `trials` threads one after another, each on a fresh make_state(), calling call(state) until it is
// cancelled after 1 + trial % 7 calls and (trial % 60) × step_us µs more. The number of trials whose
// thread did not end cancelled.
template <typename State, typename Make>
int cancel_jack_like_threads(int trials, int step_us, Make make_state, void (*call)(State*)) {
  int failures = 0;
  for (int trial = 0; trial < trials; ++trial) {
    std::unique_ptr<State> state = make_state();
    JackLikeThread<State> t{call, state.get()};
    pthread_t thread;
    if (::pthread_create(&thread, nullptr, &JackLikeThread<State>::run, &t) != 0) return trials;
    while (t.calls.load() < 1 + trial % 7) std::this_thread::yield();
    std::this_thread::sleep_for(std::chrono::microseconds(step_us * (trial % 60)));
    ::pthread_cancel(thread);
    void* result = nullptr;
    ::pthread_join(thread, &result);
    failures += result == PTHREAD_CANCELED ? 0 : 1;
  }
  return failures;
}

}  // namespace gtr::test
