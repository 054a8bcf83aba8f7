gtr_add_test_suite(synth SOURCES test_guitar_synth.cpp DEPS gtr::synth)
