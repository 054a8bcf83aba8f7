// The OpenGL 3.3 core scene: guitar (body, neck, headstock, frets, markers), six vibrating strings,
// the guitarist as shaded capsules and spheres, glowing fretting targets, hit/miss marks, the
// scrolling tab strip and the HUD text. It draws a FrameInput into whatever framebuffer is bound.
//
// The guitar is built once in the fretboard frame (gtr/core/guitar.h) and placed in the world with
// the IK scene's world_from_fretboard map — the same one the hands are solved with, so a fingertip
// lands on the string it was posed on. That map is a reflection (det -1, see ik/frames.h), which
// only flips triangle winding: nothing is back-face culled.
//
// Threads: construct, draw and destroy on the thread whose GL context is current (the main thread
// for a window). Needs a 3.3 core context (OffscreenRenderer and Window make one).
#pragma once

#include <memory>

#include "gtr/ik/scene.h"
#include "gtr/render/camera.h"
#include "gtr/render/frame_input.h"

namespace gtr::render {

class Renderer {
 public:
  // Keeps a reference to the scene (and so its board): they must outlive the renderer.
  explicit Renderer(const ik::Scene& scene);
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  // Clears and draws the frame into the bound framebuffer's (0,0,width,height) viewport.
  void draw(const FrameInput& frame, const Camera& camera, int width_px, int height_px);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace gtr::render
