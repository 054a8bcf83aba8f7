gtr_add_stage(synth SOURCES guitar_synth.cpp wav_file.cpp DEPS gtr::core PkgConfig::SNDFILE)
