add_executable(guitarist main.cpp options.cpp pipeline.cpp score_checks.cpp signals.cpp terminal_keys.cpp cmd_play.cpp cmd_tab.cpp cmd_render.cpp cmd_compare.cpp cmd_transcribe.cpp cmd_eval.cpp cmd_pose.cpp cmd_live.cpp cmd_batch.cpp realtime_common.cpp live_loop.cpp)
target_link_libraries(guitarist PRIVATE gtr::midi gtr::compare gtr::tabs gtr::fingering gtr::ik gtr::perform gtr::synth gtr::core CLI11::CLI11 nlohmann_json::nlohmann_json)
gtr_warnings(guitarist)
# CLI11 2.1 is header-only and its validators (CLI::ExistingFile, ...) are objects whose code every
# file including it generates again: ~6 s of CPU per file at -O2 -g, ~18 s under ASan, which a
# precompiled header does not save. Batches of 7 files: CLI11 3 times instead of 12, 3 batches for
# 2 cores. CI turns this on (scripts/test.sh, sanitize.sh).
if(GTR_UNITY_APP)
  set_target_properties(guitarist PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 7)
endif()
# The video path of `render -o out.mp4` (and the window) when the renderer is built.
if(GTR_WITH_RENDER)
  target_link_libraries(guitarist PRIVATE gtr::render)
  target_compile_definitions(guitarist PRIVATE GTR_WITH_RENDER)
  target_sources(guitarist PRIVATE live_view.cpp app_window.cpp video_output.cpp)  # the live window's picture, the windows' set-up
endif()
# Real-time audio for `play` (and `live`) when built with it.
if(GTR_WITH_AUDIO)
  target_link_libraries(guitarist PRIVATE gtr::synth_audio)
  target_compile_definitions(guitarist PRIVATE GTR_WITH_AUDIO)
endif()
# `live` needs the MIDI input too (and the audio output above).
if(GTR_WITH_LIVE_MIDI)
  target_link_libraries(guitarist PRIVATE gtr::midi_live)
  target_compile_definitions(guitarist PRIVATE GTR_WITH_LIVE_MIDI)
endif()
