cmake_minimum_required(VERSION 3.25)
project(guitarist VERSION 0.1.0 LANGUAGES CXX)

# Options only at top level (Box2D's habit). Device and display parts can be switched off so that
# every stage's tests build and run on a machine with no sound card, MIDI device or display.
option(GTR_WITH_AUDIO "Real-time audio output through RtAudio" ON)
option(GTR_WITH_LIVE_MIDI "Live MIDI input through RtMidi" ON)
option(GTR_WITH_RENDER "OpenGL window and video through GLFW and GLM" ON)
option(GTR_BUILD_TESTS "Build the GoogleTest suites" ON)
option(GTR_BUILD_BENCHMARKS "Build the Google Benchmark programs" ON)
option(GTR_WERROR "Treat compiler warnings as errors (CI turns this on)" OFF)
option(GTR_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(GTR_FUZZ "Build the libFuzzer targets of fuzz/ (clang; implies the sanitizers)" OFF)
option(GTR_SANITIZE_THREAD "Build with ThreadSanitizer (not with GTR_SANITIZE or GTR_FUZZ)" OFF)
# Compile time (CI's three builds): GoogleTest parsed once for all the suites; the app's files, each
# of which builds CLI11's validator objects (code generated in every file that includes it), in
# batches of files (CI turns it on; off, an edit recompiles one file, not its batch).
option(GTR_PCH "Precompiled GoogleTest and standard headers for the test suites" ON)
option(GTR_UNITY_APP "Compile the app's files in a few batches (unity build): CLI11 once per batch" OFF)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

if(GTR_FUZZ)
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
elseif(GTR_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
  # GCC 12's ASan instrumentation makes -Wmaybe-uninitialized fire inside libstdc++ (std::regex's
  # std::function): false positives, the plain build keeps the warning.
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    add_compile_options(-Wno-maybe-uninitialized)
  endif()
elseif(GTR_SANITIZE_THREAD)
  add_compile_options(-fsanitize=thread -fno-omit-frame-pointer)
  add_link_options(-fsanitize=thread)
endif()

find_package(PkgConfig REQUIRED)
find_package(Threads REQUIRED)
find_package(CLI11 CONFIG REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
pkg_check_modules(SNDFILE REQUIRED IMPORTED_TARGET sndfile)
if(GTR_WITH_AUDIO)
  pkg_check_modules(RTAUDIO REQUIRED IMPORTED_TARGET rtaudio)
  # libjack, when there is one, for the JACK server's shutdown notice (synth/realtime_output.cpp).
  pkg_check_modules(JACK IMPORTED_TARGET jack)
endif()
if(GTR_WITH_LIVE_MIDI)
  pkg_check_modules(RTMIDI REQUIRED IMPORTED_TARGET rtmidi)
endif()
# GLM is always needed: the ik stage does its vector math with it (render uses it too).
find_package(glm REQUIRED)
if(GTR_WITH_RENDER)
  find_package(glfw3 3.3 REQUIRED)
  find_package(OpenGL REQUIRED)
endif()

# gtr_add_stage(NAME SOURCES... [DEPS ...]): one library per stage folder, alias gtr::NAME,
# public headers under include/gtr/NAME, private headers beside the sources.
function(gtr_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor
                                           -Wcast-align -Wunused)
  if(GTR_WERROR)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
endfunction()

function(gtr_add_stage name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  add_library(gtr_${name} STATIC ${ARG_SOURCES})
  add_library(gtr::${name} ALIAS gtr_${name})
  target_include_directories(gtr_${name} PUBLIC ${PROJECT_SOURCE_DIR}/include
                                         PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(gtr_${name} PUBLIC ${ARG_DEPS})
  gtr_warnings(gtr_${name})
endfunction()

include(cmake/BasicPitch.cmake)

# Stages, in pipeline order: each may depend only on the ones above it.
add_subdirectory(src/core)
add_subdirectory(midi)
add_subdirectory(tabs)
add_subdirectory(src/fingering)
add_subdirectory(src/ik)
add_subdirectory(synth)
add_subdirectory(src/compare)
add_subdirectory(src/perform)
if(GTR_WITH_RENDER)
  add_subdirectory(src/render)
endif()
add_subdirectory(src/app)

if(GTR_FUZZ)
  add_subdirectory(fuzz)
endif()
if(GTR_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
  add_subdirectory(tests)
endif()
if(GTR_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
