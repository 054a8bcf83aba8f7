// How much slower than the plain build this test binary runs, for the few tests that bound a
// wall-clock time (a latency, a deadline): their tolerance is multiplied by it. 1 in the plain
// build, so its bounds are exactly what they say; the sanitizer builds (detected from the compiler's
// own macros, no build option) are several times slower on every thread. GTR_TEST_SLOWDOWN=x
// overrides it (>= 1), e.g. for a valgrind run.
#pragma once

#include <cstdlib>

#if defined(__SANITIZE_THREAD__)  // GCC
#define GTR_TEST_TSAN 1
#elif defined(__SANITIZE_ADDRESS__)
#define GTR_TEST_ASAN 1
#elif defined(__has_feature)  // clang
#if __has_feature(thread_sanitizer)
#define GTR_TEST_TSAN 1
#elif __has_feature(address_sanitizer)
#define GTR_TEST_ASAN 1
#endif
#endif

namespace gtr::test {

inline double timing_slowdown() {
  if (const char* e = std::getenv("GTR_TEST_SLOWDOWN")) {
    const double v = std::atof(e);
    if (v >= 1.0) return v;
  }
#if defined(GTR_TEST_TSAN)
  return 5.0;  // TSan: 5-15x CPU, but these tests mostly wait on JACK's clock
#elif defined(GTR_TEST_ASAN)
  return 3.0;  // ASan + UBSan at -O1: ~2-3x
#else
  return 1.0;
#endif
}

}  // namespace gtr::test
