// Running a callback of a foreign real-time thread safe from JACK's thread cancellation.
//
// JACK2 runs each client's process thread with *asynchronous* cancellation and, when the client is
// deactivated or closed (RtAudio's stop, RtMidi's close, and RtAudio's own close when the server
// dies), pthread_cancel()s it wherever it is. A cancel landing inside a noexcept function unwinds
// into it and ends the program (std::terminate, "terminate called without an active exception":
// seen when the JACK server was killed under a live performance), and one landing in the middle of
// our code can leave its state half-written. So our callbacks run with the thread's cancellation
// *deferred*; a cancel requested meanwhile acts when the asynchronous type is restored, on the way
// out, where nothing of ours is left to clean up.
//
// The type, not the state: glibc 2.36's cancellation signal handler acts on any thread whose type
// is asynchronous, whatever its state, so a cancel signalled just before PTHREAD_CANCEL_DISABLE took
// effect still lands inside (tests/synth, StreamEngineDeathTest). pthread_setcanceltype only updates
// a flag of the calling thread: no lock, no allocation, no system call, fit for the audio callback.
#pragma once

#include <pthread.h>

namespace gtr {

namespace detail {
// The thread's cancellation type on entry to a callback. Thread-local, not a local: a local whose
// address is taken (pthread_setcanceltype writes it) gets an exception-table cleanup under ASan
// (use-after-scope), and see below why the calling frame must have none.
inline thread_local int t_cancel_type_on_entry = PTHREAD_CANCEL_DEFERRED;
}  // namespace detail

// Calls fn(args...) with this thread's cancellation deferred: the whole body of a callback that a
// foreign thread calls. The code of the calling frame before the call and after it runs with the
// thread's asynchronous type, so a cancel can land on any of its instructions. The unwinder passes
// a frame without an exception table, but one with a table (an object with a destructor, a
// noexcept region, ASan's use-after-scope) ends the program there (std::terminate) wherever the
// instruction is outside the table's call sites. So the caller keeps no locals with addresses and
// no objects with destructors, and does all its work in fn: a [[gnu::noinline]] noexcept function
// taking its arguments by value. Not noexcept itself: a cancel requested meanwhile acts when the
// old type is restored, inside pthread_setcanceltype, and unwinds out through the caller.
template <typename... A>
[[gnu::always_inline]] inline void call_uncancellable(void (*fn)(A...) noexcept, A... args) {
  ::pthread_setcanceltype(PTHREAD_CANCEL_DEFERRED, &detail::t_cancel_type_on_entry);
  fn(args...);
  if (detail::t_cancel_type_on_entry != PTHREAD_CANCEL_DEFERRED)
    ::pthread_setcanceltype(detail::t_cancel_type_on_entry, nullptr);
}

}  // namespace gtr
