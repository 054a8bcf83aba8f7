#include "gtr/render/renderer.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/type_ptr.hpp>
#include <numbers>
#include <stdexcept>
#include <string>

#include "font.h"
#include "geometry.h"
#include "gl_loader.h"

namespace gtr::render {

using detail::Vertex;

namespace {

constexpr float kPi = std::numbers::pi_v<float>;

// --- Shaders -------------------------------------------------------------------------------------

// Lit geometry: key, fill and rim lights plus a sky/ground ambient; wrap lighting for skin; Blinn
// highlights; Reinhard tone map and gamma at the end (albedos are linear).
const char* kLitVs = R"(#version 330 core
layout(location = 0) in vec3 a_pos;
layout(location = 1) in vec3 a_normal;
layout(location = 2) in vec3 a_color;
layout(location = 3) in float a_shininess;
uniform mat4 u_view_proj;
uniform mat4 u_model;
uniform mat3 u_normal_mat;
out vec3 v_world;
out vec3 v_normal;
out vec3 v_color;
out float v_shininess;
void main() {
  vec4 w = u_model * vec4(a_pos, 1.0);
  v_world = w.xyz;
  v_normal = u_normal_mat * a_normal;
  v_color = a_color;
  v_shininess = a_shininess;
  gl_Position = u_view_proj * w;
})";

const char* kLitFs = R"(#version 330 core
in vec3 v_world;
in vec3 v_normal;
in vec3 v_color;
in float v_shininess;
uniform vec3 u_eye;
uniform vec4 u_color;      // rgb albedo; a > 0.5: use it instead of the vertex colour
uniform vec2 u_material;   // x shininess (when u_color.a > 0.5), y wrap (0 plain, ~0.4 skin)
uniform vec3 u_emissive;
out vec4 frag;
vec3 light(vec3 n, vec3 v, vec3 l, vec3 col, float sh, float wrap, float ks) {
  float d = max((dot(n, l) + wrap) / (1.0 + wrap), 0.0);
  vec3 h = normalize(l + v);
  float s = sh > 0.0 ? pow(max(dot(n, h), 0.0), sh) * ks * (sh + 8.0) / 25.0 : 0.0;
  return col * (d + s * step(0.0, dot(n, l)));
}
void main() {
  vec3 n = normalize(v_normal);
  vec3 v = normalize(u_eye - v_world);
  bool uni = u_color.a > 0.5;
  vec3 albedo = uni ? u_color.rgb : v_color;
  float sh = uni ? u_material.x : v_shininess;
  float wrap = u_material.y;
  float ks = sh > 0.0 ? 0.22 : 0.0;
  vec3 sky = vec3(0.30, 0.33, 0.40), ground = vec3(0.10, 0.08, 0.07);
  vec3 c = albedo * mix(ground, sky, 0.5 + 0.5 * n.y) * 0.9;
  c += albedo * light(n, v, normalize(vec3(0.45, 0.85, 0.65)), vec3(1.00, 0.93, 0.82) * 1.25, sh, wrap, ks);
  c += albedo * light(n, v, normalize(vec3(-0.75, 0.25, 0.55)), vec3(0.45, 0.55, 0.75) * 0.55, sh, wrap, ks * 0.5);
  c += albedo * light(n, v, normalize(vec3(-0.2, 0.5, -1.0)), vec3(0.70, 0.75, 0.90) * 0.45, sh, wrap, ks);
  // Specular terms above are scaled by albedo; add a little white highlight for metal and varnish.
  vec3 h = normalize(normalize(vec3(0.45, 0.85, 0.65)) + v);
  c += sh > 0.0 ? vec3(pow(max(dot(n, h), 0.0), sh * 2.0) * 0.25 * min(sh / 30.0, 1.0)) : vec3(0.0);
  c += u_emissive;
  c = c / (1.0 + c) * 1.18;
  c = pow(max(c, vec3(0.0)), vec3(1.0 / 2.2));
  frag = vec4(c, 1.0);
})";

// The backdrop in one full-screen pass: each pixel's view ray meets the floor (y = 0) under a soft
// spotlight with a contact shadow below the player, or shows the studio's vertical gradient. No
// floor mesh and no blending: on llvmpipe, fill rate is what a frame costs.
const char* kBackdropVs = R"(#version 330 core
void main() {
  vec2 p = vec2((gl_VertexID << 1) & 2, gl_VertexID & 2);
  gl_Position = vec4(p * 2.0 - 1.0, 1.0, 1.0);
})";

const char* kBackdropFs = R"(#version 330 core
uniform mat4 u_inv_view_proj;
uniform vec3 u_eye;
uniform vec2 u_screen;
out vec4 frag;
void main() {
  vec2 ndc = gl_FragCoord.xy / u_screen * 2.0 - 1.0;
  vec4 far = u_inv_view_proj * vec4(ndc, 1.0, 1.0);
  vec3 dir = normalize(far.xyz / far.w - u_eye);
  float sy = gl_FragCoord.y / u_screen.y;
  vec3 c = mix(vec3(0.07, 0.065, 0.07), vec3(0.20, 0.22, 0.27), sy);
  if (dir.y < -1e-4 && u_eye.y > 0.0) {
    vec3 hit = u_eye + dir * (-u_eye.y / dir.y);
    float d = length(hit.xz - vec2(0.0, 150.0));
    float spot = exp(-d * d / (1500.0 * 1500.0));
    float shadow = 1.0 - 0.45 * exp(-d * d / (430.0 * 430.0));
    vec3 floor_col = vec3(0.55, 0.47, 0.40) * (0.22 + 0.85 * spot) * shadow;
    c = mix(c, floor_col, 1.0 - smoothstep(1900.0, 3300.0, d));
  }
  frag = vec4(c, 1.0);
})";

// Additive glows in the world: discs, rings and the blur band of a vibrating string.
const char* kGlowVs = R"(#version 330 core
layout(location = 0) in vec3 a_pos;
layout(location = 1) in vec3 a_uv_mode;
layout(location = 2) in vec4 a_color;
uniform mat4 u_view_proj;
out vec3 v_uv_mode;
out vec4 v_color;
void main() {
  v_uv_mode = a_uv_mode;
  v_color = a_color;
  gl_Position = u_view_proj * vec4(a_pos, 1.0);
})";

const char* kGlowFs = R"(#version 330 core
in vec3 v_uv_mode;
in vec4 v_color;
out vec4 frag;
void main() {
  vec2 uv = v_uv_mode.xy;
  float r = length(uv), a;
  if (v_uv_mode.z < 0.5) a = exp(-r * r * 3.5) * (1.0 - smoothstep(0.85, 1.0, r));  // disc
  else if (v_uv_mode.z < 1.5) a = exp(-pow((r - 0.70) / 0.14, 2.0));                // ring
  else a = 1.0 - uv.y * uv.y;                                                       // band
  frag = vec4(v_color.rgb * v_color.a * a, 1.0);
})";

// Screen-space overlay in pixels: solid quads (uv.x < 0) and font glyphs.
const char* kUiVs = R"(#version 330 core
layout(location = 0) in vec2 a_pos;
layout(location = 1) in vec2 a_uv;
layout(location = 2) in vec4 a_color;
uniform vec2 u_screen;
out vec2 v_uv;
out vec4 v_color;
void main() {
  v_uv = a_uv;
  v_color = a_color;
  gl_Position = vec4(a_pos.x / u_screen.x * 2.0 - 1.0, 1.0 - a_pos.y / u_screen.y * 2.0, 0.0, 1.0);
})";

const char* kUiFs = R"(#version 330 core
in vec2 v_uv;
in vec4 v_color;
uniform sampler2D u_font;
out vec4 frag;
void main() {
  float a = v_uv.x < 0.0 ? 1.0 : texture(u_font, v_uv).r;
  frag = vec4(v_color.rgb, v_color.a * a);
})";

GLuint compile(GLenum type, const char* src) {
  const GLuint s = glCreateShader(type);
  glShaderSource(s, 1, &src, nullptr);
  glCompileShader(s);
  GLint ok = 0;
  glGetShaderiv(s, GL_COMPILE_STATUS, &ok);
  if (!ok) {
    char log[2048];
    glGetShaderInfoLog(s, sizeof log, nullptr, log);
    throw std::runtime_error(std::string("shader compile failed: ") + log);
  }
  return s;
}

GLuint program(const char* vs, const char* fs) {
  const GLuint v = compile(GL_VERTEX_SHADER, vs), f = compile(GL_FRAGMENT_SHADER, fs);
  const GLuint p = glCreateProgram();
  glAttachShader(p, v);
  glAttachShader(p, f);
  glLinkProgram(p);
  glDeleteShader(v);
  glDeleteShader(f);
  GLint ok = 0;
  glGetProgramiv(p, GL_LINK_STATUS, &ok);
  if (!ok) {
    char log[2048];
    glGetProgramInfoLog(p, sizeof log, nullptr, log);
    throw std::runtime_error(std::string("shader link failed: ") + log);
  }
  return p;
}

// A vertex array with one interleaved buffer; attributes given as (count of floats) in order.
struct Buffer {
  GLuint vao = 0, vbo = 0;
  GLsizei count = 0;
  void create(std::initializer_list<int> attributes) {
    glGenVertexArrays(1, &vao);
    glGenBuffers(1, &vbo);
    glBindVertexArray(vao);
    glBindBuffer(GL_ARRAY_BUFFER, vbo);
    int stride = 0;
    for (int a : attributes) stride += a;
    int offset = 0;
    GLuint index = 0;
    for (int a : attributes) {
      glEnableVertexAttribArray(index);
      glVertexAttribPointer(index, a, GL_FLOAT, GL_FALSE, stride * static_cast<GLsizei>(sizeof(float)),
                            reinterpret_cast<const void*>(static_cast<std::uintptr_t>(offset) * sizeof(float)));
      offset += a;
      ++index;
    }
    glBindVertexArray(0);
  }
  template <class T>
  void upload(const std::vector<T>& data, GLenum usage) {
    glBindBuffer(GL_ARRAY_BUFFER, vbo);
    glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(data.size() * sizeof(T)),
                 data.empty() ? nullptr : data.data(), usage);
    count = static_cast<GLsizei>(data.size());
  }
  void draw() const {
    if (count == 0) return;
    glBindVertexArray(vao);
    glDrawArrays(GL_TRIANGLES, 0, count);
  }
  void destroy() {
    if (vbo) glDeleteBuffers(1, &vbo);
    if (vao) glDeleteVertexArrays(1, &vao);
    vbo = vao = 0;
  }
};

struct GlowVertex {
  glm::vec3 pos;
  glm::vec3 uv_mode;
  glm::vec4 color;
};
struct UiVertex {
  glm::vec2 pos;
  glm::vec2 uv;
  glm::vec4 color;
};

struct MaterialLook {
  glm::vec3 albedo;
  float shininess;
  float wrap;
};
MaterialLook look(Material m) {
  switch (m) {
    case Material::kSkin:
      return {{0.58f, 0.34f, 0.23f}, 9.0f, 0.45f};
    case Material::kShirt:
      return {{0.040f, 0.045f, 0.065f}, 4.0f, 0.15f};
    case Material::kTrousers:
      return {{0.035f, 0.033f, 0.038f}, 3.0f, 0.1f};
    case Material::kHair:
      return {{0.045f, 0.028f, 0.018f}, 18.0f, 0.2f};
    case Material::kShoe:
      return {{0.015f, 0.011f, 0.008f}, 40.0f, 0.0f};
    case Material::kWood:
      return {{0.16f, 0.08f, 0.04f}, 14.0f, 0.0f};
  }
  return {{0.5f, 0.5f, 0.5f}, 0.0f, 0.0f};
}

// Nylon trebles, wound basses (index 0 = string 1); radii slightly above the real ones so a string
// stays visible at a metre and a half.
constexpr std::array<float, kStrings> kStringRadius{0.42f, 0.46f, 0.56f, 0.48f, 0.56f, 0.65f};
const std::array<glm::vec3, kStrings> kStringColor{glm::vec3(0.80f, 0.78f, 0.72f), glm::vec3(0.80f, 0.78f, 0.72f),
                                                   glm::vec3(0.80f, 0.78f, 0.72f), glm::vec3(0.72f, 0.66f, 0.52f),
                                                   glm::vec3(0.72f, 0.66f, 0.52f), glm::vec3(0.72f, 0.66f, 0.52f)};

}  // namespace

struct Renderer::Impl {
  const ik::Scene& scene;
  detail::GuitarDims dims;
  GLuint lit = 0, glow = 0, ui = 0, backdrop = 0, font_tex = 0, empty_vao = 0;
  Buffer guitar, sphere, small_sphere, cylinder, strings, glows, overlay;
  std::vector<glm::vec4> drawn_spheres;  // centre + radius of the joint spheres already drawn this frame
  std::vector<Vertex> string_verts;
  std::vector<GlowVertex> glow_verts;
  std::vector<UiVertex> ui_verts;
  glm::mat4 view_proj{1.0f};

  explicit Impl(const ik::Scene& s) : scene(s), dims(detail::guitar_dims(s.board())) {
    lit = program(kLitVs, kLitFs);
    glow = program(kGlowVs, kGlowFs);
    ui = program(kUiVs, kUiFs);
    backdrop = program(kBackdropVs, kBackdropFs);
    glGenVertexArrays(1, &empty_vao);
    for (Buffer* b : {&guitar, &sphere, &small_sphere, &cylinder, &strings}) b->create({3, 3, 3, 1});
    glows.create({3, 3, 4});
    overlay.create({2, 2, 4});
    guitar.upload(detail::build_guitar(scene), GL_STATIC_DRAW);
    // Vertex work matters on llvmpipe too: fingers (a few pixels wide) get a coarse sphere.
    sphere.upload(detail::unit_sphere(14, 24), GL_STATIC_DRAW);
    small_sphere.upload(detail::unit_sphere(7, 12), GL_STATIC_DRAW);
    cylinder.upload(detail::unit_cylinder(16), GL_STATIC_DRAW);
    // Font atlas: glyph i in cell i of a (95 * 6) x 8 single-channel texture.
    const int w = detail::kGlyphCount * 6, h = 8;
    std::vector<std::uint8_t> pixels(static_cast<std::size_t>(w * h), 0);
    for (int i = 0; i < detail::kGlyphCount; ++i)
      for (int r = 0; r < detail::kGlyphH; ++r) {
        const std::uint8_t bits = detail::glyph_row(static_cast<char>(detail::kFirstGlyph + i), r);
        for (int c = 0; c < detail::kGlyphW; ++c)
          if (bits & (1u << (detail::kGlyphW - 1 - c))) pixels[static_cast<std::size_t>(r * w + i * 6 + c)] = 255;
      }
    glGenTextures(1, &font_tex);
    glBindTexture(GL_TEXTURE_2D, font_tex);
    glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
    glTexImage2D(GL_TEXTURE_2D, 0, GL_R8, w, h, 0, GL_RED, GL_UNSIGNED_BYTE, pixels.data());
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
  }
  ~Impl() {
    for (Buffer* b : {&guitar, &sphere, &small_sphere, &cylinder, &strings, &glows, &overlay}) b->destroy();
    glDeleteVertexArrays(1, &empty_vao);
    glDeleteProgram(backdrop);
    glDeleteProgram(lit);
    glDeleteProgram(glow);
    glDeleteProgram(ui);
    glDeleteTextures(1, &font_tex);
  }

  glm::vec3 fb(double x, double y, double z) const { return glm::vec3(scene.to_world(ik::FretboardPoint(x, y, z)).mm); }

  void set_lit_common(const Camera& cam) {
    glUseProgram(lit);
    glUniformMatrix4fv(glGetUniformLocation(lit, "u_view_proj"), 1, GL_FALSE, glm::value_ptr(view_proj));
    glUniform3fv(glGetUniformLocation(lit, "u_eye"), 1, glm::value_ptr(cam.eye_world_mm()));
    set_object(glm::mat4(1.0f), glm::mat3(1.0f));
    set_material(glm::vec4(0.0f), glm::vec2(0.0f), glm::vec3(0.0f));
  }
  void set_object(const glm::mat4& model, const glm::mat3& normal) {
    glUniformMatrix4fv(glGetUniformLocation(lit, "u_model"), 1, GL_FALSE, glm::value_ptr(model));
    glUniformMatrix3fv(glGetUniformLocation(lit, "u_normal_mat"), 1, GL_FALSE, glm::value_ptr(normal));
  }
  void set_material(const glm::vec4& color, const glm::vec2& material, const glm::vec3& emissive) {
    glUniform4fv(glGetUniformLocation(lit, "u_color"), 1, glm::value_ptr(color));
    glUniform3fv(glGetUniformLocation(lit, "u_emissive"), 1, glm::value_ptr(emissive));
    glUniform2f(glGetUniformLocation(lit, "u_material"), material.x, material.y);
  }

  void draw_sphere(const glm::vec3& c, const glm::vec3& radii) {
    const glm::mat4 model = glm::scale(glm::translate(glm::mat4(1.0f), c), radii);
    set_object(model, glm::mat3(glm::scale(glm::mat4(1.0f), 1.0f / radii)));
    (std::max({radii.x, radii.y, radii.z}) > 30.0f ? sphere : small_sphere).draw();
  }
  // A capsule's end cap; chained segments share their joints, so each joint is drawn once.
  void draw_joint(const glm::vec3& c, float r) {
    for (const glm::vec4& d : drawn_spheres)
      if (d.w == r && glm::length(glm::vec3(d) - c) < 1e-3f) return;
    drawn_spheres.emplace_back(c, r);
    draw_sphere(c, glm::vec3(r));
  }
  void draw_cylinder(const glm::vec3& a, const glm::vec3& b, float r) {
    const glm::vec3 d = b - a;
    const float len = glm::length(d);
    if (len < 1e-3f) return;
    const glm::vec3 w = d / len;
    const glm::vec3 helper = std::abs(w.y) < 0.9f ? glm::vec3(0, 1, 0) : glm::vec3(1, 0, 0);
    const glm::vec3 u = glm::normalize(glm::cross(helper, w)), v = glm::cross(w, u);
    glm::mat4 model(1.0f);
    model[0] = glm::vec4(u * r, 0);
    model[1] = glm::vec4(v * r, 0);
    model[2] = glm::vec4(d, 0);
    model[3] = glm::vec4(a, 1);
    set_object(model, glm::mat3(u / r, v / r, w / len));
    cylinder.draw();
  }

  void build_strings(const FrameInput& f);
  void build_glows(const FrameInput& f);
  void build_overlay(const FrameInput& f, int w, int h);
  void draw(const FrameInput& f, const Camera& cam, int w, int h);
};

void Renderer::Impl::build_strings(const FrameInput& f) {
  string_verts.clear();
  const Fretboard& board = scene.board();
  const glm::vec3 across(scene.world_from_fretboard().linear[0]);
  const glm::vec3 normal(scene.world_from_fretboard().linear[2]);
  const int segments = 48;
  for (int s = 1; s <= kStrings; ++s) {
    const auto i = static_cast<std::size_t>(s - 1);
    const StringVibration& vib = f.strings[i];
    const double y_stop = vib.stopped_fret > 0 ? board.fret_y_mm(vib.stopped_fret) : 0.0;
    const double y_saddle = dims.saddle_y;
    auto at = [&](double y) { return fb(board.string_x_mm(s, y), y, scene.string_height_mm(y)); };
    std::vector<glm::vec3> pts;
    // Headstock slot to the nut, the nut to the stopping fret (still), then the vibrating part.
    pts.push_back(fb(board.string_x_mm(s, 0.0) * 0.8, -30.0, -2.0));
    pts.push_back(at(0.0));
    if (y_stop > 0.0) pts.push_back(at(y_stop));
    const float c = std::cos(vib.phase_rad) * vib.amplitude_mm;
    for (int k = 1; k <= segments; ++k) {
      const double u = static_cast<double>(k) / segments;
      const double y = y_stop + (y_saddle - y_stop) * u;
      pts.push_back(at(y) + across * (c * static_cast<float>(std::sin(std::numbers::pi * u))));
    }
    pts.push_back(fb(board.string_x_mm(s, y_saddle) * 0.9, dims.tie_y, dims.top_z + 7.0));
    detail::append_tube(string_verts, pts, normal, kStringRadius[i], kStringColor[i], 60.0f);
  }
  strings.upload(string_verts, GL_STREAM_DRAW);
}

void Renderer::Impl::build_glows(const FrameInput& f) {
  glow_verts.clear();
  const Fretboard& board = scene.board();
  const glm::vec3 ax(scene.world_from_fretboard().linear[0]), ay(scene.world_from_fretboard().linear[1]);
  auto quad = [&](const glm::vec3& c, const glm::vec3& u, const glm::vec3& v, float mode, const glm::vec4& col) {
    const GlowVertex a{c - u - v, {-1, -1, mode}, col}, b{c + u - v, {1, -1, mode}, col};
    const GlowVertex cc{c + u + v, {1, 1, mode}, col}, d{c - u + v, {-1, 1, mode}, col};
    for (const GlowVertex& q : {a, b, cc, a, cc, d}) glow_verts.push_back(q);
  };
  auto spot = [&](int string, int fret, float z) {
    const Vec2mm p = board.press_point(string, fret);
    return fb(p.x, p.y, z);
  };
  // Coming targets: warm glow, growing and brightening as the onset nears.
  for (const TargetMark& t : f.targets) {
    const float k = std::clamp(1.0f - t.lead_s / 1.5f, 0.0f, 1.0f);
    const float r = 6.0f + 6.0f * k;
    quad(spot(t.string, t.fret, 0.3f), ax * r, ay * r, 0.0f, {1.0f, 0.62f, 0.15f, 0.25f + 0.9f * k * k});
  }
  // Hits: a green ring that widens and fades; misses: a red flash where the note should have been.
  for (const NoteMark& m : f.marks) {
    const float fade = std::clamp(1.0f - m.age_s / 0.6f, 0.0f, 1.0f);
    if (fade <= 0.0f) continue;
    if (m.hit) {
      const float r = 8.0f + 14.0f * (1.0f - fade);
      quad(spot(m.string, m.fret, 0.4f), ax * r, ay * r, 1.0f, {0.3f, 1.0f, 0.45f, 0.9f * fade});
    } else {
      const float flash = 0.5f + 0.5f * std::cos(m.age_s * 2.0f * kPi * 6.0f);
      quad(spot(m.string, m.fret, 0.4f), ax * 15.0f, ay * 15.0f, 0.0f, {1.0f, 0.12f, 0.08f, 1.4f * fade * flash});
      quad(spot(m.string, m.fret, 0.4f), ax * 13.0f, ay * 13.0f, 1.0f, {1.0f, 0.2f, 0.1f, fade});
    }
  }
  // Motion blur of vibrating strings: a faint band as wide as the swing.
  for (int s = 1; s <= kStrings; ++s) {
    const StringVibration& vib = f.strings[static_cast<std::size_t>(s - 1)];
    if (vib.amplitude_mm < 0.15f) continue;
    const double y0 = vib.stopped_fret > 0 ? board.fret_y_mm(vib.stopped_fret) : 0.0, y1 = dims.saddle_y;
    const int n = 24;
    for (int k = 0; k < n; ++k) {
      const double ua = static_cast<double>(k) / n, ub = static_cast<double>(k + 1) / n;
      const double ya = y0 + (y1 - y0) * ua, yb = y0 + (y1 - y0) * ub;
      const float wa = vib.amplitude_mm * static_cast<float>(std::sin(std::numbers::pi * ua)) + 0.3f;
      const float wb = vib.amplitude_mm * static_cast<float>(std::sin(std::numbers::pi * ub)) + 0.3f;
      const glm::vec3 pa = fb(board.string_x_mm(s, ya), ya, scene.string_height_mm(ya));
      const glm::vec3 pb = fb(board.string_x_mm(s, yb), yb, scene.string_height_mm(yb));
      const glm::vec4 col(0.75f, 0.8f, 1.0f, 0.22f);
      const GlowVertex a{pa - ax * wa, {0, -1, 2}, col}, b{pa + ax * wa, {0, 1, 2}, col};
      const GlowVertex c{pb + ax * wb, {0, 1, 2}, col}, d{pb - ax * wb, {0, -1, 2}, col};
      for (const GlowVertex& q : {a, b, c, a, c, d}) glow_verts.push_back(q);
    }
  }
  glows.upload(glow_verts, GL_STREAM_DRAW);
}

void Renderer::Impl::build_overlay(const FrameInput& f, int w, int h) {
  ui_verts.clear();
  const float k = static_cast<float>(h) / 720.0f;
  auto rect = [&](float x0, float y0, float x1, float y1, const glm::vec4& c0, const glm::vec4& c1) {
    const UiVertex a{{x0, y0}, {-1, -1}, c0}, b{{x1, y0}, {-1, -1}, c0}, c{{x1, y1}, {-1, -1}, c1},
        d{{x0, y1}, {-1, -1}, c1};
    for (const UiVertex& q : {a, b, c, a, c, d}) ui_verts.push_back(q);
  };
  const float atlas_w = static_cast<float>(detail::kGlyphCount * 6);
  auto text = [&](float x, float y, float scale, const std::string& utf8, const glm::vec4& col) {
    for (char ch : detail::to_glyphs(utf8)) {
      int i = static_cast<unsigned char>(ch) - detail::kFirstGlyph;
      if (i < 0 || i >= detail::kGlyphCount) i = '?' - detail::kFirstGlyph;
      const float u0 = static_cast<float>(i * 6) / atlas_w, u1 = static_cast<float>(i * 6 + 5) / atlas_w;
      const float v1 = 7.0f / 8.0f;
      const float x1 = x + 5 * scale, y1 = y + 7 * scale;
      const UiVertex a{{x, y}, {u0, 0}, col}, b{{x1, y}, {u1, 0}, col}, c{{x1, y1}, {u1, v1}, col},
          d{{x, y1}, {u0, v1}, col};
      for (const UiVertex& q : {a, b, c, a, c, d}) ui_verts.push_back(q);
      x += 6 * scale;
    }
  };
  const float ts = std::max(1.0f, std::round(2.0f * k));  // text pixel size

  // HUD panel, top left.
  if (!f.hud.empty()) {
    std::size_t longest = 0;
    for (const auto& line : f.hud) longest = std::max(longest, detail::to_glyphs(line).size());
    const float lh = 10.0f * ts;
    const float pw = static_cast<float>(longest) * 6.0f * ts + 24.0f * k,
                ph = static_cast<float>(f.hud.size()) * lh + 16.0f * k;
    rect(14 * k, 14 * k, 14 * k + pw, 14 * k + ph, {0, 0, 0, 0.5f}, {0, 0, 0, 0.5f});
    for (std::size_t i = 0; i < f.hud.size(); ++i)
      text(26 * k, 22 * k + static_cast<float>(i) * lh, ts, f.hud[i],
           i == 0 ? glm::vec4(1.0f, 0.85f, 0.5f, 1.0f) : glm::vec4(0.92f, 0.92f, 0.92f, 1.0f));
  }

  // Tab strip along the bottom: six lines, string 1 on top, the playhead a fifth of the way in.
  const float line_gap = 15.0f * k, margin = 10.0f * k;
  const float x0 = 14.0f * k, x1 = static_cast<float>(w) - 14.0f * k;
  const float y1 = static_cast<float>(h) - 18.0f * k, y0 = y1 - (6.0f * line_gap + 2.0f * margin);
  rect(x0, y0, x1, y1, {0.02f, 0.02f, 0.03f, 0.62f}, {0.02f, 0.02f, 0.03f, 0.62f});
  const char* names = "eBGDAE";
  const float label_w = 26.0f * k;
  const float lx0 = x0 + label_w, lx1 = x1 - 8.0f * k;
  const float playhead = lx0 + (lx1 - lx0) * static_cast<float>(f.tab_past_s / (f.tab_past_s + f.tab_future_s));
  const float px_per_s = (lx1 - playhead) / static_cast<float>(f.tab_future_s);
  for (int s = 0; s < kStrings; ++s) {
    const float ly = y0 + margin + (static_cast<float>(s) + 0.5f) * line_gap;
    rect(lx0, ly - 0.5f * k, lx1, ly + 0.5f * k, {0.55f, 0.55f, 0.6f, 0.8f}, {0.55f, 0.55f, 0.6f, 0.8f});
    text(x0 + 8.0f * k, ly - 3.5f * ts * 0.75f, ts * 0.75f, std::string(1, names[s]), {0.7f, 0.7f, 0.75f, 1.0f});
  }
  for (const TabNote& n : f.tab) {
    const float x = playhead + static_cast<float>(n.onset_s - f.time_s) * px_per_s;
    if (x < lx0 + 4.0f * k || x > lx1 - 4.0f * k) continue;
    const std::string label = std::to_string(n.fret);
    const float tw = static_cast<float>(label.size()) * 6.0f * ts * 0.75f;
    const float ly = y0 + margin + (static_cast<float>(n.string - 1) + 0.5f) * line_gap;
    const glm::vec4 col = n.state > 0   ? glm::vec4(0.4f, 1.0f, 0.5f, 1.0f)
                          : n.state < 0 ? glm::vec4(1.0f, 0.3f, 0.25f, 1.0f)
                                        : glm::vec4(1.0f, 1.0f, 1.0f, 1.0f);
    rect(x - tw * 0.5f - 2.0f * k, ly - 6.0f * k, x + tw * 0.5f + 1.0f * k, ly + 6.0f * k, {0.02f, 0.02f, 0.03f, 0.95f},
         {0.02f, 0.02f, 0.03f, 0.95f});
    text(x - tw * 0.5f, ly - 3.5f * ts * 0.75f, ts * 0.75f, label, col);
  }
  rect(playhead - 1.0f * k, y0 + 3.0f * k, playhead + 1.0f * k, y1 - 3.0f * k, {1.0f, 0.6f, 0.15f, 0.9f},
       {1.0f, 0.6f, 0.15f, 0.9f});
  if (f.progress >= 0.0f) {
    const float p = std::clamp(f.progress, 0.0f, 1.0f);
    rect(x0, y1 + 5.0f * k, x1, y1 + 8.0f * k, {0.2f, 0.2f, 0.22f, 0.8f}, {0.2f, 0.2f, 0.22f, 0.8f});
    rect(x0, y1 + 5.0f * k, x0 + (x1 - x0) * p, y1 + 8.0f * k, {1.0f, 0.6f, 0.15f, 0.9f}, {1.0f, 0.6f, 0.15f, 0.9f});
  }
  overlay.upload(ui_verts, GL_STREAM_DRAW);
}

void Renderer::Impl::draw(const FrameInput& f, const Camera& cam, int w, int h) {
  glViewport(0, 0, w, h);
  glClearColor(0.05f, 0.05f, 0.06f, 1.0f);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  glDisable(GL_CULL_FACE);

  // Backdrop: studio gradient and the lit floor (never black, so an empty scene shows something).
  const glm::vec2 screen(static_cast<float>(w), static_cast<float>(h));
  view_proj = cam.projection(screen.x / screen.y) * cam.view();
  glDisable(GL_DEPTH_TEST);
  glDisable(GL_BLEND);
  glUseProgram(backdrop);
  const glm::mat4 inv = glm::inverse(view_proj);
  glUniformMatrix4fv(glGetUniformLocation(backdrop, "u_inv_view_proj"), 1, GL_FALSE, glm::value_ptr(inv));
  glUniform3fv(glGetUniformLocation(backdrop, "u_eye"), 1, glm::value_ptr(cam.eye_world_mm()));
  glUniform2f(glGetUniformLocation(backdrop, "u_screen"), screen.x, screen.y);
  glBindVertexArray(empty_vao);
  glDrawArrays(GL_TRIANGLES, 0, 3);

  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_LEQUAL);
  set_lit_common(cam);
  guitar.draw();
  build_strings(f);
  strings.draw();
  drawn_spheres.clear();
  for (const Capsule& c : f.capsules) {
    const MaterialLook m = look(c.material);
    set_material(glm::vec4(m.albedo, 1.0f), {m.shininess, m.wrap}, glm::vec3(0.0f));
    draw_cylinder(c.a_world_mm, c.b_world_mm, c.radius_mm);
    draw_joint(c.a_world_mm, c.radius_mm);
    draw_joint(c.b_world_mm, c.radius_mm);
  }
  for (const Sphere& s : f.spheres) {
    const MaterialLook m = look(s.material);
    set_material(glm::vec4(m.albedo, 1.0f), {m.shininess, m.wrap}, glm::vec3(0.0f));
    draw_sphere(s.center_world_mm, s.radius_mm * s.scale);
  }

  // Glows: additive, tested against depth but not writing it.
  build_glows(f);
  glEnable(GL_BLEND);
  glBlendFunc(GL_ONE, GL_ONE);
  glDepthMask(GL_FALSE);
  glUseProgram(glow);
  glUniformMatrix4fv(glGetUniformLocation(glow, "u_view_proj"), 1, GL_FALSE, glm::value_ptr(view_proj));
  glows.draw();
  glDepthMask(GL_TRUE);

  // Overlay.
  glDisable(GL_DEPTH_TEST);
  glBlendFunc(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA);
  glUseProgram(ui);
  glUniform1i(glGetUniformLocation(ui, "u_font"), 0);
  glUniform2f(glGetUniformLocation(ui, "u_screen"), screen.x, screen.y);
  glActiveTexture(GL_TEXTURE0);
  glBindTexture(GL_TEXTURE_2D, font_tex);
  build_overlay(f, w, h);
  overlay.draw();
  glDisable(GL_BLEND);
  glEnable(GL_DEPTH_TEST);
  glBindVertexArray(0);
}

Renderer::Renderer(const ik::Scene& scene) : impl_(std::make_unique<Impl>(scene)) {}
Renderer::~Renderer() = default;
void Renderer::draw(const FrameInput& frame, const Camera& camera, int width_px, int height_px) {
  impl_->draw(frame, camera, width_px, height_px);
}

}  // namespace gtr::render
