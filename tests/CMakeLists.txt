# One test executable per stage, mirroring the source tree.
set(GTR_SHARED_DATA_DIR "${PROJECT_SOURCE_DIR}/../shared/data" CACHE PATH
    "Folder holding classtab/, classtab-midi/ and midi-edge/ (tests skip when it is absent)")

set(GTR_TEST_SUPPORT_DIR ${CMAKE_CURRENT_SOURCE_DIR}/support)

function(gtr_test_flags target)
  target_include_directories(${target} PRIVATE ${GTR_TEST_SUPPORT_DIR})
  # -pthread (it defines _REENTRANT) on every suite, as RtMidi's and RtAudio's flags put it on the
  # live suites: the shared precompiled header is used only where the macros it saw are the same.
  target_compile_options(${target} PRIVATE -pthread)
  target_compile_definitions(${target} PRIVATE
    GTR_SHARED_DATA_DIR="${GTR_SHARED_DATA_DIR}"
    GTR_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    GTR_BINARY_DIR="${PROJECT_BINARY_DIR}")
  gtr_warnings(${target})
endfunction()

# GoogleTest and the standard headers most suites include, precompiled once for all the suites
# (same flags in one build; a suite's extra definitions do not touch these headers): 1.4-1.9 s less
# CPU per test file at -O2 -g. Not nlohmann json: what it costs is code generated in every file
# that includes it, which a precompiled header does not save, and the files without it would pay.
# Its own target, so a build of a few suites (the TSan job's) compiles no other suite's sources.
if(GTR_PCH)
  file(CONFIGURE OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/test_pch.cpp CONTENT "// Owner of the suites' precompiled header.\n")
  add_library(gtr_test_pch OBJECT ${CMAKE_CURRENT_BINARY_DIR}/test_pch.cpp)
  target_link_libraries(gtr_test_pch PRIVATE GTest::gtest)
  gtr_test_flags(gtr_test_pch)
  target_precompile_headers(gtr_test_pch PRIVATE <gtest/gtest.h> <algorithm> <cmath> <filesystem> <fstream> <string>
                                                 <vector>)
endif()

function(gtr_add_test_suite name)
  # LOCK: tests that share a resource (e.g. "jack": each starts a JACK server) never run at once.
  cmake_parse_arguments(ARG "" "LOCK" "SOURCES;DEPS" ${ARGN})
  add_executable(test_${name} ${ARG_SOURCES})
  target_link_libraries(test_${name} PRIVATE ${ARG_DEPS} GTest::gtest GTest::gtest_main)
  gtr_test_flags(test_${name})
  if(GTR_PCH)
    target_precompile_headers(test_${name} REUSE_FROM gtr_test_pch)
  endif()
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
