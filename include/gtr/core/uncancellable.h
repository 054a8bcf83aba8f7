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

#include <utility>

namespace gtr {

// Calls f() with this thread's cancellation deferred. Deliberately not noexcept: a pending cancel
// unwinds out through this frame when the old type is restored.
template <typename F>
void run_uncancellable(F&& f) {
  int old_type = PTHREAD_CANCEL_DEFERRED;
  ::pthread_setcanceltype(PTHREAD_CANCEL_DEFERRED, &old_type);
  std::forward<F>(f)();
  if (old_type != PTHREAD_CANCEL_DEFERRED) ::pthread_setcanceltype(old_type, nullptr);
}

}  // namespace gtr
