// How much slower than the plain build this test binary runs, for the few tests that bound a
// wall-clock time (a latency, a deadline): their tolerance is multiplied by it. 1 in the plain
// build, so its bounds are exactly what they say; the sanitizer builds (detected from the compiler's
// own macros, no build option) are several times slower on every thread. GTR_TEST_SLOWDOWN=x
// overrides it (>= 1), e.g. for a valgrind run.
#pragma once

#include <cstdlib>

#if defined(__has_feature)
#if __has_feature(thread_sanitizer) && !defined(__SANITIZE_THREAD__)
#define __SANITIZE_THREAD__ 1
#endif
#if __has_feature(address_sanitizer) && !defined(__SANITIZE_ADDRESS__)
#define __SANITIZE_ADDRESS__ 1
#endif
#endif

namespace gtr::test {

inline double timing_slowdown() {
  if (const char* e = std::getenv("GTR_TEST_SLOWDOWN")) {
    const double v = std::atof(e);
    if (v >= 1.0) return v;
  }
#if defined(__SANITIZE_THREAD__)
  return 5.0;  // TSan: 5-15x CPU, but these tests mostly wait on JACK's clock
#elif defined(__SANITIZE_ADDRESS__)
  return 3.0;  // ASan + UBSan at -O1: ~2-3x
#else
  return 1.0;
#endif
}

}  // namespace gtr::test
