gtr_add_stage(compare SOURCES analysis.cpp align.cpp basic_pitch.cpp compare.cpp fft.cpp metrics.cpp png.cpp report.cpp
                              tfjs_graph.cpp
              DEPS gtr::core gtr::synth nlohmann_json::nlohmann_json Threads::Threads)
# Where the build fetched the Basic Pitch model (cmake/BasicPitch.cmake); empty when it did not.
set_source_files_properties(basic_pitch.cpp PROPERTIES COMPILE_DEFINITIONS "GTR_BASIC_PITCH_DIR=\"${GTR_BASIC_PITCH_DIR}\"")
