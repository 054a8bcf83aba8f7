gtr_add_stage(fingering SOURCES plan.cpp lowest_fret.cpp DEPS gtr::core)
