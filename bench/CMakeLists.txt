# Benchmarks live apart from tests; each is its own program.

# synth_bench: our strings against STK's Plucked. STK (Debian's libstk-dev, no pkg-config file)
# is linked here only; the benchmark is skipped when it is absent.
find_path(STK_INCLUDE_DIR Plucked.h PATH_SUFFIXES stk)
find_library(STK_LIBRARY stk)
if(STK_INCLUDE_DIR AND STK_LIBRARY)
  add_executable(synth_bench synth_bench.cpp)
  target_include_directories(synth_bench SYSTEM PRIVATE ${STK_INCLUDE_DIR})
  target_link_libraries(synth_bench PRIVATE gtr::synth ${STK_LIBRARY} benchmark::benchmark)
  gtr_warnings(synth_bench)
  # piece_render_bench: a 10-minute six-string piece through `guitarist render` (child process, the
  # whole job) against six stk::Plucked playing the same notes; our stages timed one by one.
  add_executable(piece_render_bench piece_render_bench.cpp)
  target_include_directories(piece_render_bench SYSTEM PRIVATE ${STK_INCLUDE_DIR})
  target_link_libraries(piece_render_bench PRIVATE gtr::midi gtr::fingering gtr::ik gtr::perform gtr::synth ${STK_LIBRARY})
  target_compile_definitions(piece_render_bench PRIVATE GTR_GUITARIST="$<TARGET_FILE:guitarist>")
  add_dependencies(piece_render_bench guitarist)
  gtr_warnings(piece_render_bench)
else()
  message(STATUS "STK (libstk-dev) not found: synth_bench skipped")
endif()

# fingering_bench: window (W = 8) and global modes on a 10,000-note piece, live p99 per note.
add_executable(fingering_bench fingering_bench.cpp)
target_link_libraries(fingering_bench PRIVATE gtr::fingering benchmark::benchmark)
gtr_warnings(fingering_bench)

# ik_bench: FABRIK vs CCD on the FABRIK paper's 10-joint chain; a full two-arm ten-finger pose.
add_executable(ik_bench ik_bench.cpp)
target_link_libraries(ik_bench PRIVATE gtr::ik benchmark::benchmark)
gtr_warnings(ik_bench)
# ik_perform_sweep: notes hit through the perform stage, built-in piece and every classtab-midi file.
add_executable(ik_perform_sweep ik_perform_sweep.cpp)
target_link_libraries(ik_perform_sweep PRIVATE gtr::perform gtr::ik gtr::midi gtr::fingering)
target_compile_definitions(ik_perform_sweep PRIVATE GTR_SHARED_CLASSTAB_MIDI="${PROJECT_SOURCE_DIR}/../shared/data/classtab-midi")
gtr_warnings(ik_perform_sweep)
# live_sweep: every classtab-midi file through the live path (perform::LivePerformer) with a
# simulated clock at its written tempo: hit % per file and the misses by reason.
add_executable(live_sweep live_sweep.cpp)
target_link_libraries(live_sweep PRIVATE gtr::perform gtr::midi gtr::fingering)
target_compile_definitions(live_sweep PRIVATE GTR_SHARED_CLASSTAB_MIDI="${PROJECT_SOURCE_DIR}/../shared/data/classtab-midi")
gtr_warnings(live_sweep)
# play_block_bench: the work of `guitarist play` per 64-frame block against the block's 1.33 ms.
add_executable(play_block_bench play_block_bench.cpp)
target_link_libraries(play_block_bench PRIVATE gtr::perform gtr::ik gtr::fingering gtr::synth benchmark::benchmark)
gtr_warnings(play_block_bench)

# compare_bench: a 3-minute piece compared against its score and against audio (target < 5 s).
# compare_sweep: F1 over every classtab-midi file, our synth and FluidSynth (not a benchmark: a
# program that prints the figures the compare tests check on a subset).
add_executable(compare_bench compare_bench.cpp)
target_link_libraries(compare_bench PRIVATE gtr::compare gtr::fingering gtr::ik gtr::perform gtr::synth benchmark::benchmark)
gtr_warnings(compare_bench)
add_executable(compare_sweep compare_sweep.cpp)
target_link_libraries(compare_sweep PRIVATE gtr::compare gtr::midi gtr::fingering gtr::ik gtr::perform gtr::synth)
target_compile_definitions(compare_sweep PRIVATE GTR_SHARED_CLASSTAB_MIDI="${PROJECT_SOURCE_DIR}/../shared/data/classtab-midi")
gtr_warnings(compare_sweep)

# render_bench: 720p frames per second (llvmpipe) and the real-time factor of the whole video job.
if(GTR_WITH_RENDER)
  add_executable(render_bench render_bench.cpp)
  target_link_libraries(render_bench PRIVATE gtr::render gtr::fingering gtr::perform gtr::synth benchmark::benchmark)
  gtr_warnings(render_bench)
endif()

# live_latency: MIDI in to sound out of `guitarist live` against FluidSynth on a dummy JACK server
# (64- and 128-frame periods, sample-accurate from one JACK client), and a 5,000 events/s flood.
if(GTR_WITH_LIVE_MIDI AND GTR_WITH_AUDIO)
  pkg_check_modules(JACK IMPORTED_TARGET jack)
  if(JACK_FOUND)
    add_executable(live_latency live_latency.cpp)
    target_include_directories(live_latency PRIVATE ${PROJECT_SOURCE_DIR}/tests/support ${PROJECT_SOURCE_DIR}/tests/live)
    target_link_libraries(live_latency PRIVATE PkgConfig::JACK PkgConfig::RTMIDI)
    target_compile_definitions(live_latency PRIVATE GTR_BINARY_DIR="${PROJECT_BINARY_DIR}")
    add_dependencies(live_latency guitarist)
    gtr_warnings(live_latency)
  endif()
endif()

# scale_bench: `guitarist tab` and `guitarist render` (child processes) on generated MIDI files of 1k
# to 1M notes (about 100 MB): wall and CPU time, peak RSS and the growth exponent between sizes.
add_executable(scale_bench scale_bench.cpp)
target_link_libraries(scale_bench PRIVATE gtr::midi gtr::core)
target_compile_definitions(scale_bench PRIVATE GTR_GUITARIST="$<TARGET_FILE:guitarist>")
add_dependencies(scale_bench guitarist)
gtr_warnings(scale_bench)
# memory_bench: peak RSS of `guitarist render` and `pose` on the arpeggio study at 5 and 40 minutes
# (their ratio) and of render on a million notes, optionally against another build's binary.
add_executable(memory_bench memory_bench.cpp)
target_link_libraries(memory_bench PRIVATE gtr::midi gtr::core)
target_compile_definitions(memory_bench PRIVATE GTR_GUITARIST="$<TARGET_FILE:guitarist>")
add_dependencies(memory_bench guitarist)
gtr_warnings(memory_bench)
# transcribe_sweep: the learned transcriber (Basic Pitch) blind on FluidSynth's and our renders of
# every classtab-midi file, and our render against FluidSynth's through it (a program, like compare_sweep).
add_executable(transcribe_sweep transcribe_sweep.cpp)
target_link_libraries(transcribe_sweep PRIVATE gtr::compare gtr::midi gtr::fingering gtr::ik gtr::perform gtr::synth)
target_compile_definitions(transcribe_sweep PRIVATE GTR_SHARED_CLASSTAB_MIDI="${PROJECT_SOURCE_DIR}/../shared/data/classtab-midi")
gtr_warnings(transcribe_sweep)

# play_first_sound: launch of `guitarist play FILE` to its first sample above -40 dBFS, heard by a
# JACK client of its own on a private dummy-driver server.
if(GTR_WITH_LIVE_MIDI AND GTR_WITH_AUDIO)
  pkg_check_modules(JACK IMPORTED_TARGET jack)
  if(JACK_FOUND)
    add_executable(play_first_sound play_first_sound.cpp)
    target_include_directories(play_first_sound PRIVATE ${PROJECT_SOURCE_DIR}/tests/support ${PROJECT_SOURCE_DIR}/tests/live)
    target_link_libraries(play_first_sound PRIVATE gtr::midi gtr::core PkgConfig::JACK PkgConfig::RTMIDI)
    target_compile_definitions(play_first_sound PRIVATE GTR_BINARY_DIR="${PROJECT_BINARY_DIR}")
    add_dependencies(play_first_sound guitarist)
    gtr_warnings(play_first_sound)
  endif()
endif()
