#include "gtr/render/camera.h"

#include <algorithm>
#include <cmath>
#include <glm/gtc/matrix_transform.hpp>

namespace gtr::render {

glm::vec3 Camera::eye_world_mm() const {
  const glm::vec3 dir(std::cos(pitch_rad) * std::sin(yaw_rad), std::sin(pitch_rad),
                      std::cos(pitch_rad) * std::cos(yaw_rad));
  return target_world_mm + distance_mm * dir;
}

glm::mat4 Camera::view() const { return glm::lookAt(eye_world_mm(), target_world_mm, glm::vec3(0, 1, 0)); }

glm::mat4 Camera::projection(float aspect) const { return glm::perspective(fov_y_rad, aspect, near_mm, far_mm); }

glm::vec3 Camera::project_px(const glm::vec3& world_mm, int width, int height) const {
  const glm::vec4 eye = view() * glm::vec4(world_mm, 1.0f);
  const glm::vec4 clip = projection(static_cast<float>(width) / static_cast<float>(height)) * eye;
  const glm::vec3 ndc = glm::vec3(clip) / clip.w;
  return {(ndc.x * 0.5f + 0.5f) * static_cast<float>(width), (0.5f - ndc.y * 0.5f) * static_cast<float>(height),
          -eye.z};
}

Camera Camera::looking(const glm::vec3& eye, const glm::vec3& target, float fov_y_rad) {
  Camera c;
  const glm::vec3 d = eye - target;
  c.target_world_mm = target;
  c.distance_mm = glm::length(d);
  c.yaw_rad = std::atan2(d.x, d.z);
  c.pitch_rad = std::asin(d.y / c.distance_mm);
  c.fov_y_rad = fov_y_rad;
  c.near_mm = std::max(5.0f, 0.02f * c.distance_mm);
  return c;
}

std::optional<CameraPreset> parse_camera_preset(std::string_view n) {
  if (n == "audience") return CameraPreset::kAudience;
  if (n == "player") return CameraPreset::kPlayer;
  if (n == "closeup" || n == "close-up") return CameraPreset::kCloseUp;
  if (n == "side") return CameraPreset::kSide;
  return std::nullopt;
}

Camera camera_preset(CameraPreset preset, const ik::Scene& scene, const glm::vec3& hand) {
  const auto fb = [&](double x, double y, double z) {
    return glm::vec3(scene.to_world(ik::FretboardPoint(x, y, z)).mm);
  };
  const auto& board = scene.board();
  const glm::vec3 chest(scene.skeleton().chest_world_mm());
  const glm::vec3 fret7 = fb(0, board.fret_y_mm(7), 0);
  const glm::vec3 board_normal(scene.world_from_fretboard().linear[2]);
  switch (preset) {
    case CameraPreset::kAudience: {
      // The whole seated player, from the front and a little to his left (the neck's side).
      const glm::vec3 target =
          glm::vec3(0.0f, 0.0f, 0.0f) + glm::vec3(chest.x + 60.0f, chest.y - 230.0f, chest.z + 120.0f);
      return Camera::looking(target + glm::vec3(900.0f, 420.0f, 2300.0f), target, 0.62f);
    }
    case CameraPreset::kPlayer: {
      // The eyes: above and a little in front of the chest, looking down over the neck.
      // Just in front of the face (the head is centred 225 mm above the chest), leaning over the
      // neck as players do when they look at their left hand.
      const glm::vec3 eyes = chest + glm::vec3(90.0f, 330.0f, 330.0f);
      const glm::vec3 target = fb(0, board.fret_y_mm(8), 0);
      return Camera::looking(eyes, target, 0.9f);
    }
    case CameraPreset::kCloseUp: {
      // Off the board's face toward the nut side, centred between the hand and the board.
      const glm::vec3 on_board = fb(0, scene.to_fretboard(ik::WorldPoint(glm::dvec3(hand))).mm.y, 0);
      const glm::vec3 target = 0.7f * on_board + 0.3f * hand;
      const glm::vec3 along(scene.world_from_fretboard().linear[1]);
      const glm::vec3 eye = target + 330.0f * glm::normalize(board_normal + 0.35f * glm::vec3(0, 1, 0) - 0.25f * along);
      return Camera::looking(eye, target, 0.62f);
    }
    case CameraPreset::kSide: {
      // From the player's left, looking back along the neck toward the body.
      const glm::vec3 target = fret7 + glm::vec3(-150.0f, -40.0f, -60.0f);
      return Camera::looking(target + glm::vec3(1700.0f, 300.0f, 800.0f), target, 0.62f);
    }
  }
  return Camera{};
}

}  // namespace gtr::render
