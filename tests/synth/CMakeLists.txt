gtr_add_test_suite(synth SOURCES test_guitar_synth.cpp test_stream_engine.cpp DEPS gtr::synth Threads::Threads)
