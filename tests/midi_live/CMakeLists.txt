gtr_add_test_suite(midi_live SOURCES test_live_input.cpp DEPS gtr::midi_live PkgConfig::RTMIDI LOCK jack)
