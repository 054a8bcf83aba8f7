#include "gtr/render/window.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "gl_loader.h"
#include "glfw_context.h"
#include "gtr/render/renderer.h"

namespace gtr::render {

struct Window::Impl {
  const ik::Scene& scene;
  GLFWwindow* window = nullptr;
  std::unique_ptr<Renderer> renderer;
  CameraPreset preset = CameraPreset::kAudience;
  // The user's orbit on top of the preset: yaw/pitch offsets (rad) and a zoom factor.
  float d_yaw = 0.0f, d_pitch = 0.0f, zoom = 1.0f;
  bool dragging = false, zooming = false, paused = false, closing = false;
  double last_x = 0.0, last_y = 0.0;
  glm::vec3 focus{0.0f};
  bool has_focus = false;
  double last_time = 0.0;
  Camera camera;

  explicit Impl(const ik::Scene& s) : scene(s) {}
  ~Impl() {
    if (window) {
      glfwMakeContextCurrent(window);
      renderer.reset();
      glfwDestroyWindow(window);
      detail::glfw_release();
    }
  }

  static Impl* self(GLFWwindow* w) { return static_cast<Impl*>(glfwGetWindowUserPointer(w)); }
  void reset_orbit() { d_yaw = d_pitch = 0.0f, zoom = 1.0f; }

  static void on_key(GLFWwindow* w, int key, int, int action, int) {
    if (action != GLFW_PRESS) return;
    Impl* me = self(w);
    switch (key) {
      case GLFW_KEY_1:
        me->preset = CameraPreset::kAudience, me->reset_orbit();
        break;
      case GLFW_KEY_2:
        me->preset = CameraPreset::kPlayer, me->reset_orbit();
        break;
      case GLFW_KEY_3:
        me->preset = CameraPreset::kCloseUp, me->reset_orbit();
        break;
      case GLFW_KEY_4:
        me->preset = CameraPreset::kSide, me->reset_orbit();
        break;
      case GLFW_KEY_R:
        me->reset_orbit();
        break;
      case GLFW_KEY_SPACE:
        me->paused = !me->paused;
        break;
      case GLFW_KEY_ESCAPE:
      case GLFW_KEY_Q:
        me->closing = true;
        glfwSetWindowShouldClose(w, GLFW_TRUE);
        break;
      default:
        break;
    }
  }
  static void on_button(GLFWwindow* w, int button, int action, int) {
    Impl* me = self(w);
    glfwGetCursorPos(w, &me->last_x, &me->last_y);
    if (button == GLFW_MOUSE_BUTTON_LEFT) me->dragging = action == GLFW_PRESS;
    if (button == GLFW_MOUSE_BUTTON_RIGHT) me->zooming = action == GLFW_PRESS;
  }
  static void on_cursor(GLFWwindow* w, double x, double y) {
    Impl* me = self(w);
    const double dx = x - me->last_x, dy = y - me->last_y;
    me->last_x = x, me->last_y = y;
    if (me->dragging) {
      me->d_yaw -= static_cast<float>(dx) * 0.006f;
      me->d_pitch = std::clamp(me->d_pitch + static_cast<float>(dy) * 0.006f, -1.3f, 1.3f);
    }
    if (me->zooming) me->zoom = std::clamp(me->zoom * std::exp(static_cast<float>(dy) * 0.005f), 0.15f, 6.0f);
  }
  static void on_scroll(GLFWwindow* w, double, double dy) {
    Impl* me = self(w);
    me->zoom = std::clamp(me->zoom * std::exp(-static_cast<float>(dy) * 0.1f), 0.15f, 6.0f);
  }
};

Window::Window(const ik::Scene& scene) : impl_(std::make_unique<Impl>(scene)) {}
Window::~Window() = default;

void Window::open(int w, int h, const std::string& title) {
  if (impl_->window) throw std::logic_error("Window::open called twice");
  detail::glfw_acquire();
  try {
    impl_->window = detail::create_gl_window(w, h, title.c_str(), true, 4);
    impl_->renderer = std::make_unique<Renderer>(impl_->scene);
  } catch (...) {
    if (impl_->window) glfwDestroyWindow(impl_->window);
    impl_->window = nullptr;
    detail::glfw_release();
    throw;
  }
  glfwSwapInterval(1);
  glfwSetWindowUserPointer(impl_->window, impl_.get());
  glfwSetKeyCallback(impl_->window, &Impl::on_key);
  glfwSetMouseButtonCallback(impl_->window, &Impl::on_button);
  glfwSetCursorPosCallback(impl_->window, &Impl::on_cursor);
  glfwSetScrollCallback(impl_->window, &Impl::on_scroll);
  impl_->last_time = glfwGetTime();
}

bool Window::draw(const FrameInput& frame) {
  Impl& m = *impl_;
  if (!m.window) throw std::logic_error("Window::draw before open");
  glfwPollEvents();
  if (glfwWindowShouldClose(m.window)) return false;
  glfwMakeContextCurrent(m.window);
  // The close-up follows the hand smoothly (time constant a quarter second).
  const double now = glfwGetTime();
  const float a = m.has_focus ? static_cast<float>(1.0 - std::exp(-(now - m.last_time) / 0.25)) : 1.0f;
  m.focus += (frame.fretting_hand_world_mm - m.focus) * a;
  m.has_focus = true;
  m.last_time = now;
  Camera c = camera_preset(m.preset, m.scene, m.focus);
  c.yaw_rad += m.d_yaw;
  c.pitch_rad = std::clamp(c.pitch_rad + m.d_pitch, -1.45f, 1.45f);
  c.distance_mm *= m.zoom;
  c.near_mm = std::max(5.0f, 0.02f * c.distance_mm);
  m.camera = c;
  int fw = 0, fh = 0;
  glfwGetFramebufferSize(m.window, &fw, &fh);
  if (fw > 0 && fh > 0) {
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
    m.renderer->draw(frame, c, fw, fh);
    glfwSwapBuffers(m.window);
  }
  return !glfwWindowShouldClose(m.window);
}

bool Window::should_close() const { return !impl_->window || glfwWindowShouldClose(impl_->window); }
bool Window::paused() const { return impl_->paused; }
CameraPreset Window::preset() const { return impl_->preset; }
void Window::set_preset(CameraPreset p) {
  impl_->preset = p;
  impl_->reset_orbit();
}
const Camera& Window::camera() const { return impl_->camera; }

}  // namespace gtr::render
