gtr_add_test_suite(fingering SOURCES test_lowest_fret.cpp test_handrix.cpp test_evaluate.cpp test_fit.cpp test_finger_pass.cpp DEPS gtr::fingering)
# The rule tests look at the cost model's private header.
target_include_directories(test_fingering PRIVATE ${PROJECT_SOURCE_DIR}/src/fingering)
