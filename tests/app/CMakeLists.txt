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
# scripts/batch_dask.py on a LocalCluster of two workers, one killed mid-run, against a serial batch
# (Debian's python3 has python3-distributed; the test skips when it or the ClassTab MIDI is missing).
find_program(GTR_SYSTEM_PYTHON3 python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(GTR_SYSTEM_PYTHON3)
  add_test(NAME app.BatchDask.TwoWorkersOneKilledGiveTheSerialBytes
           COMMAND ${GTR_SYSTEM_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/test_batch_dask.py $<TARGET_FILE:guitarist>
                   ${PROJECT_SOURCE_DIR} ${GTR_SHARED_DATA_DIR} ${CMAKE_CURRENT_BINARY_DIR}/batch_dask_scratch)
  set_tests_properties(app.BatchDask.TwoWorkersOneKilledGiveTheSerialBytes PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 600)
endif()
