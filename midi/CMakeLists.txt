gtr_add_stage(midi SOURCES smf_reader.cpp smf_writer.cpp DEPS gtr::core)

# Live input is its own target so the file reader never links a device library.
if(GTR_WITH_LIVE_MIDI)
  gtr_add_stage(midi_live SOURCES live_input.cpp DEPS gtr::core PkgConfig::RTMIDI Threads::Threads)
endif()
