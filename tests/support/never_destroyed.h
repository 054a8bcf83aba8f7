// For the few objects a test deliberately never destroys (RtMidi 5.0's ~MidiOutJack frees its ring
// buffer before it closes its JACK client, so destroying one can crash its process thread): under
// LeakSanitizer the object and what it points to are marked as not leaked, so that this one known,
// wanted "leak" does not hide a real one. A no-op in the plain build.
#pragma once

#include "slowdown.h"  // GTR_TEST_ASAN: the one place that reads the compilers' sanitizer macros

#if defined(GTR_TEST_ASAN)
#include <sanitizer/lsan_interface.h>
#endif

namespace gtr::test {

template <class T>
T* never_destroyed(T* object) {
#if defined(GTR_TEST_ASAN)
  __lsan_ignore_object(object);
#endif
  return object;
}

}  // namespace gtr::test
