gtr_add_test_suite(compare SOURCES test_metrics.cpp test_compare.cpp test_classtab.cpp test_trap.cpp test_basic_pitch.cpp test_tfjs_graph.cpp
                   DEPS gtr::compare gtr::midi gtr::fingering gtr::ik gtr::perform gtr::synth nlohmann_json::nlohmann_json)
add_dependencies(test_compare guitarist)  # the command is run end to end
# The unit tests reach the private FFT and PNG helpers, and the sweep's renders (bench/compare_common.h).
target_include_directories(test_compare PRIVATE ${PROJECT_SOURCE_DIR}/src/compare ${PROJECT_SOURCE_DIR}/bench)
# The Basic Pitch tests find the model where the build fetched it (they skip, saying so, without it).
target_compile_definitions(test_compare PRIVATE GTR_TEST_BASIC_PITCH_DIR="${GTR_BASIC_PITCH_DIR}")
