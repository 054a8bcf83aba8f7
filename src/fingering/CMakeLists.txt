gtr_add_stage(fingering
  SOURCES plan.cpp planner.cpp lowest_fret.cpp cost_model.cpp linear_model.cpp handrix.cpp finger_pass.cpp live.cpp right_hand.cpp evaluate.cpp fit.cpp
  DEPS gtr::core gtr::midi)
# The window and global searches (handrix.cpp), their tables (cost_model.cpp) and the finger pass
# run about 5 % faster at -O3 than at the build type's -O2, with the same output. (Not fit.cpp:
# GCC 12 at -O3 gives a false -Wrestrict inside std::string there.)
set_source_files_properties(handrix.cpp cost_model.cpp finger_pass.cpp PROPERTIES COMPILE_OPTIONS -O3)
