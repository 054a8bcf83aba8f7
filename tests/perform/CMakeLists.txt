gtr_add_test_suite(perform SOURCES test_performance.cpp test_transport.cpp test_voices.cpp test_rehearse.cpp test_corpus.cpp DEPS gtr::perform gtr::synth gtr::midi)
target_include_directories(test_perform PRIVATE ${PROJECT_SOURCE_DIR}/src/perform)
