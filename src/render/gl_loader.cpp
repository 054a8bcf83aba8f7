#include "gl_loader.h"

#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>

#include <stdexcept>
#include <string>

#define GTR_GL_DEFINE(type, name) type gtr_##name = nullptr;
GTR_GL_FUNCTIONS(GTR_GL_DEFINE)
#undef GTR_GL_DEFINE

namespace gtr::render::detail {

void load_gl_functions() {
  // The names are stringised before the macros above rename them (#name of the X argument).
#define GTR_GL_LOAD(type, name)                                   \
  gtr_##name = reinterpret_cast<type>(glfwGetProcAddress(#name)); \
  if (gtr_##name == nullptr) throw std::runtime_error(std::string("OpenGL function missing: ") + #name);
  GTR_GL_FUNCTIONS(GTR_GL_LOAD)
#undef GTR_GL_LOAD
}

}  // namespace gtr::render::detail
