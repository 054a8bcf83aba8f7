// Offscreen rendering for video and tests: a hidden GLFW window provides the GL context; frames are
// drawn into a multisampled framebuffer object, resolved and read back as RGB rows top to bottom.
// Headless machines run it under Xvfb with Mesa's llvmpipe:
//     xvfb-run -a -s "-screen 0 1920x1080x24" guitarist render FILE -o out.mp4
// Threads: use from one thread (GLFW wants its init and windows on the main thread).
#pragma once

#include <memory>

#include "gtr/ik/scene.h"
#include "gtr/render/camera.h"
#include "gtr/render/frame_input.h"
#include "gtr/render/png.h"

namespace gtr::render {

// True when GLFW can open a display (X11 DISPLAY or Wayland); tests skip without one.
bool display_available();

class OffscreenRenderer {
 public:
  // Throws std::runtime_error when no GL 3.3 context can be made (no display, no driver).
  OffscreenRenderer(const ik::Scene& scene, int width_px, int height_px, int msaa_samples = 4);
  ~OffscreenRenderer();
  OffscreenRenderer(const OffscreenRenderer&) = delete;
  OffscreenRenderer& operator=(const OffscreenRenderer&) = delete;

  int width() const;
  int height() const;
  // Draws the frame and reads it back into `out` (resized as needed).
  void render(const FrameInput& frame, const Camera& camera, RgbImage& out);
  RgbImage render(const FrameInput& frame, const Camera& camera);
  // "OpenGL 4.5 (Core Profile) Mesa ... llvmpipe": for logs and the benchmark.
  std::string gl_renderer() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace gtr::render
