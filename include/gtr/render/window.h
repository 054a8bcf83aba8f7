// The on-screen view for `guitarist play`: a GLFW window drawing FrameInputs, with the camera keys
// and the mouse orbit handled inside.
//   1 audience   2 player's eyes   3 fretboard close-up (follows the fretting hand)   4 side
//   left drag: orbit    right drag / scroll: zoom    R: back to the preset    Space: toggles paused()
//   Esc or Q: close
// Threads: GLFW requires the main thread: open, draw and destroy the window there.
#pragma once

#include <memory>
#include <string>

#include "gtr/ik/scene.h"
#include "gtr/render/camera.h"
#include "gtr/render/frame_input.h"

namespace gtr::render {

class Window {
 public:
  // The scene (and its board and skeleton) must outlive the window.
  explicit Window(const ik::Scene& scene);
  ~Window();
  Window(const Window&) = delete;
  Window& operator=(const Window&) = delete;

  // Opens the window with a GL 3.3 core context. Throws std::runtime_error (no display, no GL).
  void open(int width_px, int height_px, const std::string& title);
  // Handles input, draws the frame, swaps. Returns false once the window should close.
  bool draw(const FrameInput& frame);
  bool should_close() const;
  bool paused() const;

  CameraPreset preset() const;
  void set_preset(CameraPreset preset);
  // The camera the last frame was drawn with.
  const Camera& camera() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace gtr::render
