# End-to-end tests of the `guitarist` command: they run the built binary (as a child process).
gtr_add_test_suite(app SOURCES test_cli.cpp test_batch.cpp test_failures.cpp test_pathological.cpp test_corpora.cpp DEPS gtr::core gtr::ik nlohmann_json::nlohmann_json)
add_dependencies(test_app guitarist)
if(GTR_WITH_RENDER)
  target_compile_definitions(test_app PRIVATE GTR_WITH_RENDER)
endif()
# `play` over a private dummy JACK server (the "jack" lock keeps it apart from the live tests).
pkg_check_modules(JACK_APP IMPORTED_TARGET jack)
if(JACK_APP_FOUND AND GTR_WITH_AUDIO)
  gtr_add_test_suite(app_play SOURCES test_play.cpp DEPS gtr::core LOCK jack)
  add_dependencies(test_app_play guitarist)
endif()
