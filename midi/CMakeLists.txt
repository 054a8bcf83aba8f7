gtr_add_stage(midi SOURCES smf_reader.cpp smf_writer.cpp DEPS gtr::core)
