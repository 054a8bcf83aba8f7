// Cameras: an orbit (target, yaw, pitch, distance, field of view) in the world frame, and the
// presets the window switches between with keys 1-4. All lengths mm, angles radians.
#pragma once

#include <glm/glm.hpp>
#include <optional>
#include <string_view>

#include "gtr/ik/scene.h"

namespace gtr::render {

enum class CameraPreset {
  kAudience,  // in front of the player, a little to the side: the whole guitarist (video default)
  kPlayer,    // the player's own eyes, looking down at the board over the left hand
  kCloseUp,   // the fretboard, following the fretting hand
  kSide,      // from the player's left, along the neck
};

struct Camera {
  glm::vec3 target_world_mm{0.0f};
  float yaw_rad = 0.0f;    // 0 = eye on +z (the audience side) of the target, positive toward +x
  float pitch_rad = 0.0f;  // positive = eye above the target
  float distance_mm = 1500.0f;
  float fov_y_rad = 0.6f;
  float near_mm = 20.0f, far_mm = 20000.0f;

  glm::vec3 eye_world_mm() const;
  glm::mat4 view() const;
  glm::mat4 projection(float aspect) const;
  // Window pixel of a world point (x right, y DOWN from the top-left, as in the saved images), and
  // its depth in front of the eye (mm; <= 0 behind).
  glm::vec3 project_px(const glm::vec3& world_mm, int width, int height) const;
  // The orbit that puts the eye at `eye` looking at `target`.
  static Camera looking(const glm::vec3& eye_world_mm, const glm::vec3& target_world_mm, float fov_y_rad);
};

// "audience", "player", "closeup", "side"; nullopt otherwise.
std::optional<CameraPreset> parse_camera_preset(std::string_view name);

// The preset for this scene; the close-up is centred on `fretting_hand_world_mm`.
Camera camera_preset(CameraPreset preset, const ik::Scene& scene, const glm::vec3& fretting_hand_world_mm);

}  // namespace gtr::render
