# Every input that ever crashed a reader under the fuzzers (fuzz/regressions/<target>/) is replayed.
gtr_add_test_suite(readers SOURCES test_fuzz_regressions.cpp DEPS gtr::midi gtr::tabs gtr::compare)
# The TF.js model reader is private to src/compare.
target_include_directories(test_readers PRIVATE ${PROJECT_SOURCE_DIR}/src/compare)
