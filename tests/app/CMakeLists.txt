# End-to-end tests of the `guitarist` command: they run the built binary.
gtr_add_test_suite(app SOURCES test_cli.cpp DEPS gtr::core)
add_dependencies(test_app guitarist)
