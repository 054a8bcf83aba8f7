add_executable(guitarist main.cpp options.cpp pipeline.cpp score_checks.cpp signals.cpp terminal_keys.cpp cmd_play.cpp cmd_tab.cpp cmd_render.cpp cmd_compare.cpp cmd_transcribe.cpp cmd_eval.cpp cmd_pose.cpp cmd_live.cpp cmd_batch.cpp realtime_common.cpp live_loop.cpp)
target_link_libraries(guitarist PRIVATE gtr::midi gtr::compare gtr::tabs gtr::fingering gtr::ik gtr::perform gtr::synth gtr::core CLI11::CLI11 nlohmann_json::nlohmann_json)
gtr_warnings(guitarist)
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
