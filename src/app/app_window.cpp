#include "app_window.h"

#include <cstdlib>
#include <exception>
#include <iostream>

namespace gtr::app {

bool has_display() {
  if (std::getenv("DISPLAY") || std::getenv("WAYLAND_DISPLAY")) return true;
  std::cerr << "guitarist: no display; playing without a window (--no-window)\n";
  return false;
}

std::unique_ptr<render::Window> open_window(const ik::Scene& scene, const std::string& title) {
  auto window = std::make_unique<render::Window>(scene);
  try {
    window->open(1280, 720, title);
  } catch (const std::exception& e) {
    std::cerr << "guitarist: no window (" << e.what() << "); playing without one\n";
    return nullptr;
  }
  return window;
}

}  // namespace gtr::app
