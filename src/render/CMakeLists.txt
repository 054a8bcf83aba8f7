# The renderer: OpenGL 3.3 core through GLFW (window and hidden offscreen context), GLM math, PNG
# frames through zlib, video through an `ffmpeg` child process. Only built with GTR_WITH_RENDER.
find_package(ZLIB REQUIRED)
gtr_add_stage(render
  SOURCES gl_loader.cpp font.cpp png.cpp geometry.cpp camera.cpp renderer.cpp offscreen.cpp window.cpp
          video.cpp frame_builder.cpp performance_frames.cpp
  DEPS gtr::ik gtr::fingering gtr::core glm::glm glfw OpenGL::GL ZLIB::ZLIB)
