// GLFW's process-wide state, shared by the offscreen renderer and the window: glfwInit on first
// use, glfwTerminate when the last user goes. Main thread only. Private to src/render.
#pragma once

#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>

namespace gtr::render::detail {

// Throws std::runtime_error (with GLFW's own message) when GLFW cannot start, e.g. no display.
void glfw_acquire();
void glfw_release();
// A window with a 3.3 core context (hidden when !visible), made current, functions loaded.
GLFWwindow* create_gl_window(int width, int height, const char* title, bool visible, int samples);

}  // namespace gtr::render::detail
