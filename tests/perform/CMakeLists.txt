gtr_add_test_suite(perform SOURCES test_performance.cpp test_transport.cpp test_voices.cpp test_rehearse.cpp test_corpus.cpp test_live_performer.cpp test_stream.cpp DEPS gtr::perform gtr::synth gtr::midi nlohmann_json::nlohmann_json)
target_include_directories(test_perform PRIVATE ${PROJECT_SOURCE_DIR}/src/perform)
