gtr_add_test_suite(ik SOURCES test_frames.cpp test_min_jerk_track.cpp test_strokes.cpp test_hand_shifts.cpp test_presses.cpp test_palm.cpp test_fabrik.cpp test_arm_ik.cpp test_motion.cpp test_bvh.cpp test_pluck.cpp test_barre_collision.cpp DEPS gtr::ik gtr::midi)
target_include_directories(test_ik PRIVATE ${PROJECT_SOURCE_DIR}/src/ik)  # the planners, tested on their own
