gtr_add_stage(perform SOURCES ideal_performance.cpp DEPS gtr::fingering gtr::core)
