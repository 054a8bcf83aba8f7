gtr_add_test_suite(core SOURCES test_guitar.cpp test_hand_limits.cpp test_score.cpp test_atomic_file.cpp test_text.cpp test_run_tasks.cpp DEPS gtr::core)
