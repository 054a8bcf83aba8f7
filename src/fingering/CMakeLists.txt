gtr_add_stage(fingering
  SOURCES plan.cpp planner.cpp lowest_fret.cpp cost_model.cpp linear_model.cpp handrix.cpp finger_pass.cpp live.cpp right_hand.cpp evaluate.cpp fit.cpp
  DEPS gtr::core gtr::midi)
