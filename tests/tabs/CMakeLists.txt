gtr_add_test_suite(tabs SOURCES test_classtab.cpp DEPS gtr::tabs)
