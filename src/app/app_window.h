// The window `play` and `live` draw in, set up the same way for both: a display to draw on, then a
// 1280x720 window, or a line on stderr saying why the command plays without one. Main (GLFW) thread.
#pragma once

#ifdef GTR_WITH_RENDER

#include <memory>
#include <string>

#include "gtr/ik/scene.h"
#include "gtr/render/window.h"

namespace gtr::app {

// Whether there is a display (X11's DISPLAY or WAYLAND_DISPLAY); says so when there is none.
bool has_display();
// The window over `scene`, open; null (and said why) when it does not open.
std::unique_ptr<render::Window> open_window(const ik::Scene& scene, const std::string& title);

}  // namespace gtr::app

#endif
