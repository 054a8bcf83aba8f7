#include "gtr/render/offscreen.h"

#include <dlfcn.h>
#include <link.h>

#include <chrono>
#include <cstdlib>
#include <stdexcept>
#include <string>
#include <thread>

#include "gl_loader.h"
#include "glfw_context.h"
#include "gtr/render/renderer.h"

namespace gtr::render {

namespace detail {
namespace {
int g_users = 0;
std::string g_last_error;
void on_error(int, const char* text) { g_last_error = text ? text : ""; }
}  // namespace

void glfw_acquire() {
  if (g_users == 0) {
    glfwSetErrorCallback(on_error);
    // A display that is still starting (xvfb-run under load) gets a few chances.
    bool ok = false;
    for (int attempt = 0; attempt < 4 && !(ok = glfwInit()); ++attempt)
      std::this_thread::sleep_for(std::chrono::milliseconds(250));
    if (!ok) throw std::runtime_error("cannot start GLFW (no display? run under xvfb-run): " + g_last_error);
  }
  ++g_users;
}

void glfw_release() {
  if (g_users > 0 && --g_users == 0) glfwTerminate();
}

#if defined(__SANITIZE_ADDRESS__)  // GCC
#define GTR_ASAN 1
#elif defined(__has_feature)  // clang
#if __has_feature(address_sanitizer)
#define GTR_ASAN 1
#endif
#endif

#if defined(GTR_ASAN)
// Under AddressSanitizer only: keep the OpenGL driver (Mesa's */dri/*_dri.so) mapped until the
// process ends. glfwTerminate() closes the display and the driver is unloaded; LeakSanitizer then
// finds blocks only the driver's own globals pointed to and reports them as leaks from an "unknown
// module", which no suppression can name. Pinned (RTLD_NODELETE), the driver's globals stay
// visible and nothing is reported: these blocks were never ours nor lost.
static void pin_gl_driver() {
  dl_iterate_phdr(
      [](dl_phdr_info* info, std::size_t, void*) {
        const std::string path = info->dlpi_name ? info->dlpi_name : "";
        if (path.find("/dri/") != std::string::npos && path.ends_with("_dri.so"))
          dlopen(path.c_str(), RTLD_NOW | RTLD_NOLOAD | RTLD_NODELETE);
        return 0;
      },
      nullptr);
}
#else
static void pin_gl_driver() {}
#endif

GLFWwindow* create_gl_window(int width, int height, const char* title, bool visible, int samples) {
  glfwDefaultWindowHints();
  glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 3);
  glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 3);
  glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
  glfwWindowHint(GLFW_OPENGL_FORWARD_COMPAT, GLFW_TRUE);
  glfwWindowHint(GLFW_VISIBLE, visible ? GLFW_TRUE : GLFW_FALSE);
  glfwWindowHint(GLFW_SAMPLES, samples);
  GLFWwindow* w = glfwCreateWindow(width, height, title, nullptr, nullptr);
  if (w == nullptr) throw std::runtime_error("cannot create an OpenGL 3.3 core context: " + g_last_error);
  glfwMakeContextCurrent(w);
  load_gl_functions();
  pin_gl_driver();
  return w;
}
}  // namespace detail

bool display_available() {
  const char* x = std::getenv("DISPLAY");
  const char* wl = std::getenv("WAYLAND_DISPLAY");
  if ((x == nullptr || *x == '\0') && (wl == nullptr || *wl == '\0')) return false;
  try {
    detail::glfw_acquire();
  } catch (const std::exception&) {
    return false;
  }
  detail::glfw_release();
  return true;
}

struct OffscreenRenderer::Impl {
  int width, height;
  GLFWwindow* window = nullptr;
  GLuint msaa_fbo = 0, resolve_fbo = 0;
  GLuint msaa_color = 0, msaa_depth = 0, resolve_color = 0;
  std::unique_ptr<Renderer> renderer;
  std::vector<std::uint8_t> rows;

  Impl(const ik::Scene& scene, int w, int h, int samples) : width(w), height(h) {
    if (w <= 0 || h <= 0) throw std::invalid_argument("offscreen size must be positive");
    detail::glfw_acquire();
    try {
      window = detail::create_gl_window(64, 64, "guitarist offscreen", false, 0);
      GLint max_samples = 0;
      glGetIntegerv(GL_MAX_SAMPLES, &max_samples);
      samples = std::max(0, std::min(samples, static_cast<int>(max_samples)));
      glGenFramebuffers(1, &msaa_fbo);
      glGenFramebuffers(1, &resolve_fbo);
      glGenRenderbuffers(1, &msaa_color);
      glGenRenderbuffers(1, &msaa_depth);
      glGenRenderbuffers(1, &resolve_color);
      glBindRenderbuffer(GL_RENDERBUFFER, msaa_color);
      glRenderbufferStorageMultisample(GL_RENDERBUFFER, samples, GL_RGBA8, w, h);
      glBindRenderbuffer(GL_RENDERBUFFER, msaa_depth);
      glRenderbufferStorageMultisample(GL_RENDERBUFFER, samples, GL_DEPTH_COMPONENT24, w, h);
      glBindFramebuffer(GL_FRAMEBUFFER, msaa_fbo);
      glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, msaa_color);
      glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, msaa_depth);
      if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
        throw std::runtime_error("multisampled framebuffer incomplete");
      glBindRenderbuffer(GL_RENDERBUFFER, resolve_color);
      glRenderbufferStorage(GL_RENDERBUFFER, GL_RGBA8, w, h);
      glBindFramebuffer(GL_FRAMEBUFFER, resolve_fbo);
      glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, resolve_color);
      if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
        throw std::runtime_error("resolve framebuffer incomplete");
      renderer = std::make_unique<Renderer>(scene);
    } catch (...) {
      release();
      throw;
    }
  }
  void release() {
    if (window) {
      glfwMakeContextCurrent(window);
      renderer.reset();
      if (msaa_fbo) glDeleteFramebuffers(1, &msaa_fbo);
      if (resolve_fbo) glDeleteFramebuffers(1, &resolve_fbo);
      for (GLuint* rb : {&msaa_color, &msaa_depth, &resolve_color})
        if (*rb) glDeleteRenderbuffers(1, rb);
      glfwDestroyWindow(window);
      window = nullptr;
    }
    detail::glfw_release();
  }
  ~Impl() { release(); }

  void render(const FrameInput& f, const Camera& cam, RgbImage& out) {
    glfwMakeContextCurrent(window);
    glBindFramebuffer(GL_FRAMEBUFFER, msaa_fbo);
    renderer->draw(f, cam, width, height);
    glBindFramebuffer(GL_READ_FRAMEBUFFER, msaa_fbo);
    glBindFramebuffer(GL_DRAW_FRAMEBUFFER, resolve_fbo);
    glBlitFramebuffer(0, 0, width, height, 0, 0, width, height, GL_COLOR_BUFFER_BIT, GL_NEAREST);
    glBindFramebuffer(GL_READ_FRAMEBUFFER, resolve_fbo);
    glReadBuffer(GL_COLOR_ATTACHMENT0);
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    // RGBA is the format Mesa reads back with a plain copy (RGB goes through a slow per-pixel
    // conversion); the alpha is dropped here, and GL's bottom-to-top rows are flipped.
    const std::size_t w = static_cast<std::size_t>(width), h = static_cast<std::size_t>(height);
    rows.resize(w * h * 4);
    glReadPixels(0, 0, width, height, GL_RGBA, GL_UNSIGNED_BYTE, rows.data());
    out.width = width;
    out.height = height;
    out.rgb.resize(w * h * 3);
    for (std::size_t y = 0; y < h; ++y) {
      const std::uint8_t* src = &rows[(h - 1 - y) * w * 4];
      std::uint8_t* dst = &out.rgb[y * w * 3];
      for (std::size_t x = 0; x < w; ++x) {
        dst[3 * x] = src[4 * x];
        dst[3 * x + 1] = src[4 * x + 1];
        dst[3 * x + 2] = src[4 * x + 2];
      }
    }
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
  }
};

OffscreenRenderer::OffscreenRenderer(const ik::Scene& scene, int w, int h, int samples)
    : impl_(std::make_unique<Impl>(scene, w, h, samples)) {}
OffscreenRenderer::~OffscreenRenderer() = default;
int OffscreenRenderer::width() const { return impl_->width; }
int OffscreenRenderer::height() const { return impl_->height; }
void OffscreenRenderer::render(const FrameInput& f, const Camera& c, RgbImage& out) { impl_->render(f, c, out); }
RgbImage OffscreenRenderer::render(const FrameInput& f, const Camera& c) {
  RgbImage img;
  impl_->render(f, c, img);
  return img;
}
std::string OffscreenRenderer::gl_renderer() const {
  glfwMakeContextCurrent(impl_->window);
  const auto* version = reinterpret_cast<const char*>(glGetString(GL_VERSION));
  const auto* name = reinterpret_cast<const char*>(glGetString(GL_RENDERER));
  return std::string(version ? version : "?") + " / " + (name ? name : "?");
}

}  // namespace gtr::render
