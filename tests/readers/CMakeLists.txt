# Every input that ever crashed a reader under the fuzzers (fuzz/regressions/<target>/) is replayed.
gtr_add_test_suite(readers SOURCES test_fuzz_regressions.cpp DEPS gtr::midi gtr::tabs)
