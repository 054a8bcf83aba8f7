gtr_add_stage(synth SOURCES guitar_synth.cpp stream_engine.cpp wav_file.cpp wav_recorder.cpp DEPS gtr::core PkgConfig::SNDFILE)

# The RtAudio stream lives in its own target so every other part of the synth (and its tests)
# builds without an audio library.
if(GTR_WITH_AUDIO)
  gtr_add_stage(synth_audio SOURCES realtime_output.cpp DEPS gtr::synth PkgConfig::RTAUDIO)
  if(JACK_FOUND)
    target_link_libraries(gtr_synth_audio PRIVATE PkgConfig::JACK)
    target_compile_definitions(gtr_synth_audio PRIVATE GTR_HAVE_JACK)
  endif()
endif()
