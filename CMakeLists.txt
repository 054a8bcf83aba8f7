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

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

if(GTR_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(PkgConfig REQUIRED)
find_package(Threads REQUIRED)
find_package(CLI11 CONFIG REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
pkg_check_modules(SNDFILE REQUIRED IMPORTED_TARGET sndfile)
if(GTR_WITH_AUDIO)
  pkg_check_modules(RTAUDIO REQUIRED IMPORTED_TARGET rtaudio)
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

# Stages, in pipeline order: each may depend only on the ones above it.
add_subdirectory(src/core)
add_subdirectory(midi)
add_subdirectory(tabs)
add_subdirectory(src/fingering)
add_subdirectory(src/ik)
add_subdirectory(synth)
add_subdirectory(src/perform)
add_subdirectory(src/app)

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
