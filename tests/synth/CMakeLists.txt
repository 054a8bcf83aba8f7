gtr_add_test_suite(synth SOURCES test_guitar_synth.cpp test_stream_engine.cpp test_wav_file.cpp DEPS gtr::synth Threads::Threads)
# The locking/printing/throwing interposers in test_stream_engine.cpp must be the definitions every
# caller (libstdc++ too) binds to: export them from the executable.
set_target_properties(test_synth PROPERTIES ENABLE_EXPORTS ON)
target_link_libraries(test_synth PRIVATE ${CMAKE_DL_LIBS})
