# Pixel tests need a display: CI runs them under `xvfb-run -a -s "-screen 0 1920x1080x24"`
# (Mesa llvmpipe); without DISPLAY they skip with a message.
find_package(ZLIB REQUIRED)
gtr_add_test_suite(render SOURCES test_png.cpp test_frame_builder.cpp test_pixels.cpp test_video.cpp
                   DEPS gtr::render gtr::ik gtr::perform gtr::synth gtr::fingering gtr::core ZLIB::ZLIB nlohmann_json::nlohmann_json)
target_include_directories(test_render PRIVATE ${PROJECT_SOURCE_DIR}/src/render)  # font.h, private to the stage
