// Triangle meshes the renderer uploads once: the guitar (built in the fretboard frame, placed in
// the world), a unit sphere and a unit cylinder for the capsules, the floor. Private to src/render.
#pragma once

#include <glm/glm.hpp>
#include <vector>

#include "gtr/ik/scene.h"

namespace gtr::render::detail {

struct Vertex {
  glm::vec3 position;  // world mm (unit meshes: model space)
  glm::vec3 normal;    // unit
  glm::vec3 color;     // linear RGB albedo
  float shininess;     // Blinn exponent; 0 = matte
};

// Fretboard-frame dimensions of the guitar model (mm), shared by the mesh and the dynamic parts.
struct GuitarDims {
  double board_end_y = 0;      // end of the fingerboard (toward the body)
  double board_thickness = 6;  // the fingerboard's top is z = 0
  double top_z = -6.5;         // the soundboard's plane
  double depth = 95;           // soundboard to back
  double body_start_y = 0;     // where the body meets the neck (the 12th fret on a classical)
  double sound_hole_y = 0, sound_hole_radius = 43;
  double saddle_y = 0, tie_y = 0;
  double half_width(const Fretboard& board, double y) const;  // of the fingerboard
};
GuitarDims guitar_dims(const Fretboard& board);

// Half width of the body's outline at fretboard y (0 outside the body).
double body_half_width(const GuitarDims& d, double y);

// The guitar's static parts, triangles in the world frame.
std::vector<Vertex> build_guitar(const ik::Scene& scene);
// Unit sphere (radius 1) and cylinder (radius 1, z from 0 to 1, no caps): colour white.
std::vector<Vertex> unit_sphere(int stacks, int slices);
std::vector<Vertex> unit_cylinder(int slices);

// Appends a tube of radius r along the polyline (world mm) with per-point frames; for strings.
void append_tube(std::vector<Vertex>& out, const std::vector<glm::vec3>& points, const glm::vec3& side_axis,
                 float radius_mm, const glm::vec3& color, float shininess, int sides = 6);

}  // namespace gtr::render::detail
