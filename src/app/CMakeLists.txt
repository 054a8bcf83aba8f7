add_executable(guitarist main.cpp options.cpp cmd_tab.cpp cmd_render.cpp)
target_link_libraries(guitarist PRIVATE gtr::midi gtr::tabs gtr::fingering gtr::perform gtr::synth gtr::core CLI11::CLI11)
gtr_warnings(guitarist)
