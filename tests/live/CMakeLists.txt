# `guitarist live`: the live-hands model, and the command end to end over a private dummy JACK
# server (a keyboard client playing into it, a recorder client on its output). The recorder is a
# JACK client of the test, so the suite needs libjack (Debian: libjack-jackd2-dev) and jackd2.
pkg_check_modules(JACK IMPORTED_TARGET jack)
if(JACK_FOUND)
  gtr_add_test_suite(live SOURCES test_live_hands.cpp test_live_command.cpp
                     DEPS gtr::perform gtr::fingering gtr::midi gtr::synth PkgConfig::RTMIDI PkgConfig::JACK nlohmann_json::nlohmann_json
                     LOCK jack)
  add_dependencies(test_live guitarist)
  target_compile_definitions(test_live PRIVATE GTR_SHARED_CLASSTAB_MIDI="${PROJECT_SOURCE_DIR}/../shared/data/classtab-midi")
  if(GTR_WITH_RENDER)  # the window test needs a guitarist built with the renderer
    target_compile_definitions(test_live PRIVATE GTR_WITH_RENDER)
  endif()
else()
  message(STATUS "libjack (libjack-jackd2-dev) not found: the live tests are skipped")
endif()
