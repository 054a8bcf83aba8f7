#include "geometry.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>

namespace gtr::render::detail {

namespace {
constexpr float kPi = std::numbers::pi_v<float>;

// Albedos (linear RGB).
const glm::vec3 kRosewood{0.085f, 0.040f, 0.022f};
const glm::vec3 kSides{0.23f, 0.09f, 0.035f};
const glm::vec3 kSpruce{0.62f, 0.42f, 0.20f};
const glm::vec3 kCedarNeck{0.33f, 0.15f, 0.06f};
const glm::vec3 kFretWire{0.62f, 0.60f, 0.56f};
const glm::vec3 kBone{0.80f, 0.76f, 0.66f};
const glm::vec3 kPearl{0.85f, 0.85f, 0.80f};
const glm::vec3 kHole{0.012f, 0.008f, 0.006f};
const glm::vec3 kRosette{0.30f, 0.18f, 0.08f};
const glm::vec3 kTuner{0.70f, 0.62f, 0.35f};

// A mesh under construction in the fretboard frame; finished by mapping to the world.
struct Builder {
  std::vector<Vertex> v;
  void tri(const glm::vec3& a, const glm::vec3& b, const glm::vec3& c, const glm::vec3& n, const glm::vec3& col,
           float sh) {
    v.push_back({a, n, col, sh});
    v.push_back({b, n, col, sh});
    v.push_back({c, n, col, sh});
  }
  void quad(const glm::vec3& a, const glm::vec3& b, const glm::vec3& c, const glm::vec3& d, const glm::vec3& n,
            const glm::vec3& col, float sh) {
    tri(a, b, c, n, col, sh);
    tri(a, c, d, n, col, sh);
  }
  // Axis-aligned box in the fretboard frame.
  void box(const glm::vec3& lo, const glm::vec3& hi, const glm::vec3& col, float sh) {
    const glm::vec3 p[8] = {{lo.x, lo.y, lo.z}, {hi.x, lo.y, lo.z}, {hi.x, hi.y, lo.z}, {lo.x, hi.y, lo.z},
                            {lo.x, lo.y, hi.z}, {hi.x, lo.y, hi.z}, {hi.x, hi.y, hi.z}, {lo.x, hi.y, hi.z}};
    quad(p[4], p[5], p[6], p[7], {0, 0, 1}, col, sh);
    quad(p[0], p[3], p[2], p[1], {0, 0, -1}, col, sh);
    quad(p[0], p[1], p[5], p[4], {0, -1, 0}, col, sh);
    quad(p[3], p[7], p[6], p[2], {0, 1, 0}, col, sh);
    quad(p[1], p[2], p[6], p[5], {1, 0, 0}, col, sh);
    quad(p[0], p[4], p[7], p[3], {-1, 0, 0}, col, sh);
  }
  // A flat disc (or ring when r0 > 0) facing +z at height z.
  void disc(const glm::vec2& c, float r0, float r1, float z, const glm::vec3& col, float sh, int slices = 48) {
    for (int i = 0; i < slices; ++i) {
      const float a0 = 2 * kPi * static_cast<float>(i) / static_cast<float>(slices);
      const float a1 = 2 * kPi * static_cast<float>(i + 1) / static_cast<float>(slices);
      const glm::vec3 o0(c.x + r1 * std::cos(a0), c.y + r1 * std::sin(a0), z),
          o1(c.x + r1 * std::cos(a1), c.y + r1 * std::sin(a1), z);
      const glm::vec3 i0(c.x + r0 * std::cos(a0), c.y + r0 * std::sin(a0), z),
          i1(c.x + r0 * std::cos(a1), c.y + r0 * std::sin(a1), z);
      quad(i0, o0, o1, i1, {0, 0, 1}, col, sh);
    }
  }
};

// Smooth interpolation through (y, value) control points (Catmull-Rom), clamped at the ends.
double catmull(const std::vector<glm::dvec2>& pts, double y) {
  if (y <= pts.front().x) return pts.front().y;
  if (y >= pts.back().x) return pts.back().y;
  std::size_t i = 0;
  while (pts[i + 1].x < y) ++i;
  const auto at = [&](std::ptrdiff_t k) {
    return pts[static_cast<std::size_t>(std::clamp<std::ptrdiff_t>(k, 0, static_cast<std::ptrdiff_t>(pts.size()) - 1))]
        .y;
  };
  const auto k = static_cast<std::ptrdiff_t>(i);
  const double t = (y - pts[i].x) / (pts[i + 1].x - pts[i].x);
  const double p0 = at(k - 1), p1 = at(k), p2 = at(k + 1), p3 = at(k + 2);
  return 0.5 * ((2 * p1) + (-p0 + p2) * t + (2 * p0 - 5 * p1 + 4 * p2 - p3) * t * t +
                (-p0 + 3 * p1 - 3 * p2 + p3) * t * t * t);
}

// A classical body outline: (distance from the neck joint, half width), mm.
const std::vector<glm::dvec2>& outline() {
  static const std::vector<glm::dvec2> pts = {{-8, 0},    {-4, 55},   {4, 88},    {20, 110},  {50, 127},  {100, 138},
                                              {150, 131}, {195, 119}, {240, 131}, {290, 161}, {340, 180}, {385, 182},
                                              {425, 170}, {452, 146}, {470, 110}, {480, 62},  {484, 0}};
  return pts;
}
}  // namespace

double GuitarDims::half_width(const Fretboard& board, double y) const {
  return std::abs(board.string_x_mm(6, y)) + 4.5;
}

GuitarDims guitar_dims(const Fretboard& board) {
  GuitarDims d;
  const double L = board.spec().scale_length_mm;
  const int last = board.spec().frets;
  d.board_end_y = board.fret_y_mm(last) + 0.6 * (board.fret_y_mm(last) - board.fret_y_mm(last - 1)) + 4.0;
  d.body_start_y = board.fret_y_mm(12) + 0.0;  // a classical neck joins the body at the 12th fret
  d.sound_hole_y = d.body_start_y + 0.26 * L;
  d.sound_hole_radius = 0.066 * L;
  d.saddle_y = L;
  d.tie_y = L + 22.0;
  return d;
}

double body_half_width(const GuitarDims& d, double y) {
  const double v = y - d.body_start_y + 8.0;
  if (v <= outline().front().x || v >= outline().back().x) return 0.0;
  return std::max(0.0, catmull(outline(), v));
}

namespace {

// Body: soundboard, back and sides from the outline.
void add_body(Builder& b, const ik::Scene& scene, const GuitarDims& d) {
  const float top = static_cast<float>(d.top_z), back = static_cast<float>(d.top_z - d.depth);
  const int n = 96;
  const double y0 = d.body_start_y - 8.0, y1 = y0 + outline().back().x;
  std::vector<glm::vec2> ring;  // (x, y) around the outline
  std::vector<double> ys;
  for (int i = 0; i <= n; ++i) ys.push_back(y0 + (y1 - y0) * (0.5 - 0.5 * std::cos(std::numbers::pi * i / n)));
  for (int i = 0; i < n; ++i) {
    const double ya = ys[static_cast<std::size_t>(i)], yb = ys[static_cast<std::size_t>(i + 1)];
    const float wa = static_cast<float>(body_half_width(d, ya)), wb = static_cast<float>(body_half_width(d, yb));
    const float fa = static_cast<float>(ya), fb = static_cast<float>(yb);
    b.quad({-wa, fa, top}, {wa, fa, top}, {wb, fb, top}, {-wb, fb, top}, {0, 0, 1}, kSpruce, 12.0f);
    b.quad({-wa, fa, back}, {-wb, fb, back}, {wb, fb, back}, {wa, fa, back}, {0, 0, -1}, kSides, 20.0f);
    // Sides, normals perpendicular to the outline.
    for (float s : {-1.0f, 1.0f}) {
      const glm::vec2 ta(s * wa, fa), tb(s * wb, fb);
      const glm::vec2 t = tb - ta;
      // Outward: the tangent turned a quarter away from the centre line.
      const glm::vec3 nrm = glm::normalize(glm::vec3(s * t.y, -s * t.x, 0.0f) + glm::vec3(0, 0, 1e-6f));
      b.quad({ta.x, ta.y, top}, {tb.x, tb.y, top}, {tb.x, tb.y, back}, {ta.x, ta.y, back}, nrm, kSides, 20.0f);
    }
  }
  // Binding along the soundboard's edge, a thin light line.
  for (int i = 0; i < n; ++i) {
    const double ya = ys[static_cast<std::size_t>(i)], yb = ys[static_cast<std::size_t>(i + 1)];
    const float wa = static_cast<float>(body_half_width(d, ya)), wb = static_cast<float>(body_half_width(d, yb));
    for (float s : {-1.0f, 1.0f}) {
      const float ia = std::max(0.0f, wa - 3.0f), ib = std::max(0.0f, wb - 3.0f);
      b.quad({s * ia, static_cast<float>(ya), top + 0.05f}, {s * wa, static_cast<float>(ya), top + 0.05f},
             {s * wb, static_cast<float>(yb), top + 0.05f}, {s * ib, static_cast<float>(yb), top + 0.05f}, {0, 0, 1},
             kBone, 8.0f);
    }
  }
  const glm::vec2 hole(0.0f, static_cast<float>(d.sound_hole_y));
  const float r = static_cast<float>(d.sound_hole_radius);
  b.disc(hole, 0.0f, r, top + 0.1f, kHole, 0.0f, 64);
  b.disc(hole, r + 3.0f, r + 14.0f, top + 0.1f, kRosette, 6.0f, 64);
  b.disc(hole, r + 6.0f, r + 8.0f, top + 0.15f, kBone, 6.0f, 64);
  // Bridge with its tie block and saddle.
  const float sy = static_cast<float>(d.saddle_y);
  b.box({-92.0f, sy - 12.0f, top}, {92.0f, sy + 26.0f, top + 3.0f}, kRosewood, 30.0f);
  b.box({-40.0f, sy - 8.0f, top}, {40.0f, sy + 26.0f, top + 9.0f}, kRosewood, 30.0f);
  b.box({-40.0f, sy - 1.5f, top}, {40.0f, sy + 1.5f, static_cast<float>(scene.string_height_mm(d.saddle_y)) - 0.6f},
        kBone, 20.0f);
}

// Neck under the fingerboard, from the headstock to the body: a rounded back.
void add_neck(Builder& b, const Fretboard& board, const GuitarDims& d) {
  const int slices = 12, steps = 24;
  const float y_end = static_cast<float>(d.body_start_y) + 4.0f;
  for (int i = 0; i < steps; ++i) {
    const float ya = -6.0f + (y_end + 6.0f) * static_cast<float>(i) / steps;
    const float yb = -6.0f + (y_end + 6.0f) * static_cast<float>(i + 1) / steps;
    const float ha = static_cast<float>(d.half_width(board, std::max(0.0f, ya))),
                hb = static_cast<float>(d.half_width(board, yb));
    const float da = 19.0f + 4.0f * ya / y_end, db = 19.0f + 4.0f * yb / y_end;
    const float z0 = static_cast<float>(-d.board_thickness);
    for (int k = 0; k < slices; ++k) {
      const float a0 = kPi * static_cast<float>(k) / slices, a1 = kPi * static_cast<float>(k + 1) / slices;
      auto pt = [&](float h, float dd, float a, float y) {
        return glm::vec3(h * std::cos(a), y, z0 - dd * std::sin(a));
      };
      const glm::vec3 n0 = glm::normalize(glm::vec3(std::cos(a0) / ha, 0, -std::sin(a0) / da));
      b.quad(pt(ha, da, a0, ya), pt(hb, db, a0, yb), pt(hb, db, a1, yb), pt(ha, da, a1, ya), n0, kCedarNeck, 16.0f);
    }
  }
}

// Fingerboard: top, edges.
void add_fingerboard(Builder& b, const Fretboard& board, const GuitarDims& d) {
  const float z0 = static_cast<float>(-d.board_thickness);
  const int steps = 20;
  for (int i = 0; i < steps; ++i) {
    const float ya = static_cast<float>(d.board_end_y) * static_cast<float>(i) / steps;
    const float yb = static_cast<float>(d.board_end_y) * static_cast<float>(i + 1) / steps;
    const float ha = static_cast<float>(d.half_width(board, ya)), hb = static_cast<float>(d.half_width(board, yb));
    b.quad({-ha, ya, 0}, {ha, ya, 0}, {hb, yb, 0}, {-hb, yb, 0}, {0, 0, 1}, kRosewood, 24.0f);
    b.quad({ha, ya, 0}, {ha, ya, z0}, {hb, yb, z0}, {hb, yb, 0}, {1, 0, 0}, kRosewood, 24.0f);
    b.quad({-ha, ya, 0}, {-hb, yb, 0}, {-hb, yb, z0}, {-ha, ya, z0}, {-1, 0, 0}, kRosewood, 24.0f);
  }
  const float he = static_cast<float>(d.half_width(board, d.board_end_y)), ye = static_cast<float>(d.board_end_y);
  b.quad({-he, ye, 0}, {he, ye, 0}, {he, ye, z0}, {-he, ye, z0}, {0, 1, 0}, kRosewood, 24.0f);
}

// Fret wires (absolute frets 1..frets), rounded tops approximated by a bevelled box.
void add_frets(Builder& b, const Fretboard& board, const GuitarDims& d) {
  for (int f = 1; f <= board.spec().frets; ++f) {
    const float y = static_cast<float>(board.fret_y_mm(f));
    const float h = static_cast<float>(d.half_width(board, y)) - 0.3f;
    b.box({-h, y - 1.0f, 0.0f}, {h, y + 1.0f, 0.75f}, kFretWire, 60.0f);
    b.box({-h, y - 0.5f, 0.75f}, {h, y + 0.5f, 1.15f}, kFretWire, 60.0f);
  }
  // Position markers between the wires (3 5 7 9 12 15 17 19), pearl dots.
  for (int f : {3, 5, 7, 9, 12, 15, 17, 19}) {
    if (f > board.spec().frets) continue;
    const float y = static_cast<float>(0.5 * (board.fret_y_mm(f) + board.fret_y_mm(f - 1)));
    const float h = static_cast<float>(d.half_width(board, y));
    if (f == 12) {
      b.disc({-0.42f * h, y}, 0.0f, 3.2f, 0.05f, kPearl, 40.0f, 20);
      b.disc({0.42f * h, y}, 0.0f, 3.2f, 0.05f, kPearl, 40.0f, 20);
    } else {
      b.disc({0.0f, y}, 0.0f, 3.2f, 0.05f, kPearl, 40.0f, 20);
    }
    // Side dots on the bass edge, where the player looks.
    b.box({-h - 0.2f, y - 1.2f, -3.5f}, {-h + 0.3f, y + 1.2f, -1.1f}, kPearl, 40.0f);
  }
}

// Nut and, with a capo, the capo's bar.
void add_nut_and_capo(Builder& b, const ik::Scene& scene, const Fretboard& board, const GuitarDims& d) {
  const float h = static_cast<float>(d.half_width(board, 0.0));
  b.box({-h, -6.0f, -1.0f}, {h, 0.0f, static_cast<float>(scene.string_height_mm(0.0)) - 0.5f}, kBone, 20.0f);
  if (board.spec().capo > 0) {
    const float y = static_cast<float>(board.press_point(1, 0).y) + 1.0f;
    const float hc = static_cast<float>(d.half_width(board, y)) + 3.0f;
    b.box({-hc, y - 4.0f, 2.5f}, {hc, y + 4.0f, 9.0f}, {0.03f, 0.03f, 0.03f}, 30.0f);
  }
}

// Headstock: tilted back 12 degrees behind the nut, slotted, six tuner buttons.
void add_headstock(Builder& b) {
  const float tilt = 12.0f * kPi / 180.0f;
  const float len = 190.0f, w0 = 27.0f, w1 = 38.0f, th = 19.0f;
  Builder hs;
  hs.box({-w0, -len, -th}, {w0, -6.0f, 0.0f}, kCedarNeck, 20.0f);
  hs.box({-w1, -len, -th}, {w1, -len + 24.0f, 0.0f}, kCedarNeck, 20.0f);
  hs.box({-w0 - 0.5f, -len - 0.5f, -0.4f}, {w0 + 0.5f, -10.0f, 0.3f}, kRosewood, 30.0f);  // face veneer
  for (float sx : {-1.0f, 1.0f}) {
    hs.box({sx * 12.0f - 5.0f, -len + 30.0f, 0.31f}, {sx * 12.0f + 5.0f, -30.0f, 0.4f}, kHole, 0.0f);  // slots
    for (int k = 0; k < 3; ++k) {
      const float y = -len + 50.0f + 40.0f * static_cast<float>(k);
      hs.box({sx * w0, y - 5.0f, -th + 4.0f}, {sx * (w0 + 22.0f), y + 5.0f, -th + 12.0f}, kTuner, 50.0f);
      hs.box({sx * (w0 + 16.0f), y - 9.0f, -th + 2.0f}, {sx * (w0 + 30.0f), y + 9.0f, -th + 14.0f}, kBone, 20.0f);
    }
  }
  // Rotate about the nut's x axis (y = 0), the headstock bending away from the board's face.
  for (Vertex& vx : hs.v) {
    const auto rot = [&](const glm::vec3& p) {
      return glm::vec3(p.x, p.y * std::cos(tilt) + p.z * std::sin(tilt), -p.y * std::sin(tilt) + p.z * std::cos(tilt));
    };
    vx.position = rot(vx.position - glm::vec3(0, -6.0f, 0)) + glm::vec3(0, -6.0f, 0);
    vx.normal = rot(vx.normal);
  }
  b.v.insert(b.v.end(), hs.v.begin(), hs.v.end());
}

}  // namespace

std::vector<Vertex> build_guitar(const ik::Scene& scene) {
  const Fretboard& board = scene.board();
  const GuitarDims d = guitar_dims(board);
  Builder b;
  add_body(b, scene, d);
  add_neck(b, board, d);
  add_fingerboard(b, board, d);
  add_frets(b, board, d);
  add_nut_and_capo(b, scene, board, d);
  add_headstock(b);

  // Fretboard -> world. The normals are directions: the orthonormal linear part maps them as is.
  const ik::WorldFromFretboard& m = scene.world_from_fretboard();
  for (Vertex& vx : b.v) {
    vx.position = glm::vec3(m.linear * glm::dvec3(vx.position) + m.translation_mm);
    vx.normal = glm::normalize(glm::vec3(m.linear * glm::dvec3(vx.normal)));
  }
  return b.v;
}

std::vector<Vertex> unit_sphere(int stacks, int slices) {
  std::vector<Vertex> v;
  auto p = [&](int i, int j) {
    const float th = kPi * static_cast<float>(i) / static_cast<float>(stacks);
    const float ph = 2 * kPi * static_cast<float>(j) / static_cast<float>(slices);
    return glm::vec3(std::sin(th) * std::cos(ph), std::cos(th), std::sin(th) * std::sin(ph));
  };
  for (int i = 0; i < stacks; ++i)
    for (int j = 0; j < slices; ++j) {
      const glm::vec3 a = p(i, j), b = p(i + 1, j), c = p(i + 1, j + 1), d = p(i, j + 1);
      for (const glm::vec3& q : {a, b, c, a, c, d}) v.push_back({q, q, glm::vec3(1.0f), 0.0f});
    }
  return v;
}

std::vector<Vertex> unit_cylinder(int slices) {
  std::vector<Vertex> v;
  for (int j = 0; j < slices; ++j) {
    const float a0 = 2 * kPi * static_cast<float>(j) / static_cast<float>(slices);
    const float a1 = 2 * kPi * static_cast<float>(j + 1) / static_cast<float>(slices);
    const glm::vec3 n0(std::cos(a0), std::sin(a0), 0), n1(std::cos(a1), std::sin(a1), 0);
    const Vertex p00{n0, n0, glm::vec3(1), 0}, p01{n0 + glm::vec3(0, 0, 1), n0, glm::vec3(1), 0};
    const Vertex p10{n1, n1, glm::vec3(1), 0}, p11{n1 + glm::vec3(0, 0, 1), n1, glm::vec3(1), 0};
    for (const Vertex& q : {p00, p10, p11, p00, p11, p01}) v.push_back(q);
  }
  return v;
}

void append_tube(std::vector<Vertex>& out, const std::vector<glm::vec3>& pts, const glm::vec3& side_axis, float r,
                 const glm::vec3& color, float shininess, int sides) {
  for (std::size_t i = 0; i + 1 < pts.size(); ++i) {
    const glm::vec3 t = glm::normalize(pts[i + 1] - pts[i]);
    const glm::vec3 u = glm::normalize(side_axis - glm::dot(side_axis, t) * t);
    const glm::vec3 w = glm::cross(t, u);
    for (int k = 0; k < sides; ++k) {
      const float a0 = 2 * kPi * static_cast<float>(k) / static_cast<float>(sides);
      const float a1 = 2 * kPi * static_cast<float>(k + 1) / static_cast<float>(sides);
      const glm::vec3 n0 = std::cos(a0) * u + std::sin(a0) * w, n1 = std::cos(a1) * u + std::sin(a1) * w;
      const Vertex a{pts[i] + r * n0, n0, color, shininess}, b{pts[i + 1] + r * n0, n0, color, shininess};
      const Vertex c{pts[i + 1] + r * n1, n1, color, shininess}, d{pts[i] + r * n1, n1, color, shininess};
      for (const Vertex& q : {a, b, c, a, c, d}) out.push_back(q);
    }
  }
}

}  // namespace gtr::render::detail
