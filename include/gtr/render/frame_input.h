// What the renderer draws in one frame: plain data, world frame (ik/frames.h: +x the player's left,
// +y up, +z toward the audience), millimetres, seconds. Built from the IK pose and the performance by
// build_frame() (frame_builder.h), so the picture has one source of truth: the renderer animates
// nothing by itself.
#pragma once

#include <array>
#include <cstdint>
#include <glm/glm.hpp>
#include <string>
#include <vector>

#include "gtr/core/guitar.h"

namespace gtr::render {

enum class Material : std::uint8_t { kSkin, kShirt, kTrousers, kHair, kShoe, kWood };

// A solid segment: a cylinder capped by two half spheres (radius_mm), from a to b (world, mm).
struct Capsule {
  glm::vec3 a_world_mm{0.0f}, b_world_mm{0.0f};
  float radius_mm = 5.0f;
  Material material = Material::kSkin;
};

struct Sphere {
  glm::vec3 center_world_mm{0.0f};
  float radius_mm = 5.0f;
  Material material = Material::kSkin;
  glm::vec3 scale{1.0f};  // an ellipsoid: radius_mm * scale along the world axes
};

// One string's motion. It vibrates between the stopping point and the saddle; the drawn
// displacement is amplitude_mm * sin(pi u) * cos(phase_rad), u along the vibrating length, across
// the strings (fretboard x), where real strings swing most.
struct StringVibration {
  float amplitude_mm = 0.0f;  // envelope (0 = still), already including the decay
  float phase_rad = 0.0f;
  int stopped_fret = 0;  // absolute fret the string is stopped at (0 = nut)
};

// A coming fretting target: glows on the board, brighter as its onset nears.
struct TargetMark {
  int string = 1;
  int fret = 0;         // counted from the capo; 0 = open string (marked at the nut)
  float lead_s = 0.0f;  // onset minus now (>= 0)
  int finger = 0;       // left-hand finger 1..4, 0 open
};

// A note that just happened: hit (it sounded as written) or missed (it did not, or sounded wrong);
// shown where it should have been for a moment after its onset.
struct NoteMark {
  int string = 1;
  int fret = 0;
  float age_s = 0.0f;  // now minus onset (>= 0)
  bool hit = true;
};

// One note of the scrolling tab strip.
struct TabNote {
  double onset_s = 0.0;
  int string = 1;
  int fret = 0;
  int state = 0;  // 0 coming, 1 hit, -1 missed
};

struct FrameInput {
  double time_s = 0.0;
  std::vector<Capsule> capsules;                    // arms, fingers, torso, legs
  std::vector<Sphere> spheres;                      // joints, head
  std::array<StringVibration, kStrings> strings{};  // index 0 = string 1
  std::vector<TargetMark> targets;
  std::vector<NoteMark> marks;
  std::vector<TabNote> tab;  // notes around time_s (the strip shows a window of them)
  double tab_past_s = 1.0;   // the strip shows [time_s - tab_past_s, time_s + tab_future_s]
  double tab_future_s = 4.0;
  std::vector<std::string> hud;            // lines of text, top left
  glm::vec3 fretting_hand_world_mm{0.0f};  // what the close-up camera follows
  float progress = -1.0f;                  // 0..1 draws a progress line under the tab strip; < 0 none
};

}  // namespace gtr::render
