# One test executable per stage, mirroring the source tree.
set(GTR_SHARED_DATA_DIR "${PROJECT_SOURCE_DIR}/../shared/data" CACHE PATH
    "Folder holding classtab/, classtab-midi/ and midi-edge/ (tests skip when it is absent)")

set(GTR_TEST_SUPPORT_DIR ${CMAKE_CURRENT_SOURCE_DIR}/support)

function(gtr_add_test_suite name)
  # LOCK: tests that share a resource (e.g. "jack": each starts a JACK server) never run at once.
  cmake_parse_arguments(ARG "" "LOCK" "SOURCES;DEPS" ${ARGN})
  add_executable(test_${name} ${ARG_SOURCES})
  target_link_libraries(test_${name} PRIVATE ${ARG_DEPS} GTest::gtest GTest::gtest_main)
  target_include_directories(test_${name} PRIVATE ${GTR_TEST_SUPPORT_DIR})
  target_compile_definitions(test_${name} PRIVATE
    GTR_SHARED_DATA_DIR="${GTR_SHARED_DATA_DIR}"
    GTR_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    GTR_BINARY_DIR="${PROJECT_BINARY_DIR}")
  gtr_warnings(test_${name})
  # Prefixed with the stage, so `ctest -R <stage>` runs one stage.
  if(ARG_LOCK)
    gtest_discover_tests(test_${name} TEST_PREFIX "${name}." DISCOVERY_TIMEOUT 60 PROPERTIES RESOURCE_LOCK ${ARG_LOCK})
  else()
    gtest_discover_tests(test_${name} TEST_PREFIX "${name}." DISCOVERY_TIMEOUT 60)
  endif()
endfunction()

add_subdirectory(core)
add_subdirectory(midi)
add_subdirectory(readers)
if(GTR_WITH_LIVE_MIDI)
  add_subdirectory(midi_live)
endif()
if(GTR_WITH_LIVE_MIDI AND GTR_WITH_AUDIO)
  add_subdirectory(live)
endif()
add_subdirectory(tabs)
add_subdirectory(fingering)
add_subdirectory(ik)
add_subdirectory(synth)
add_subdirectory(perform)
add_subdirectory(compare)
if(GTR_WITH_RENDER)
  add_subdirectory(render)
endif()
add_subdirectory(app)
