gtr_add_test_suite(midi SOURCES test_smf_reader.cpp test_smf_writer.cpp test_shared_data.cpp DEPS gtr::midi)
