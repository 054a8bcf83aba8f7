gtr_add_stage(compare SOURCES analysis.cpp align.cpp compare.cpp fft.cpp metrics.cpp png.cpp report.cpp
              DEPS gtr::core gtr::synth nlohmann_json::nlohmann_json Threads::Threads)
