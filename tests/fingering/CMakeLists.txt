gtr_add_test_suite(fingering SOURCES test_lowest_fret.cpp DEPS gtr::fingering)
