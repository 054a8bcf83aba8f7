// The scene: where the guitar sits in the world (the rigid map world <- fretboard) and where each
// hand wants to be relative to the board. World frame and units as in frames.h (mm).
//
// Classical posture: the guitar rests on the left thigh, the neck rises to the player's left
// (`neck_elevation_deg` above horizontal), the headstock a little forward of the body
// (`neck_yaw_deg`), the board turned up toward the player's eyes (`board_tilt_deg`).
#pragma once

#include <glm/glm.hpp>

#include "gtr/core/guitar.h"
#include "gtr/ik/frames.h"
#include "gtr/ik/skeleton.h"

namespace gtr::ik {

struct GuitarPlacement {
  double neck_elevation_deg = 40.0;
  double neck_yaw_deg = 15.0;
  double board_tilt_deg = 12.0;
  // The 12th fret on the neck's centre line, from the left shoulder joint (world axes, mm).
  glm::dvec3 twelfth_fret_from_left_shoulder_mm{-150.0, -230.0, 280.0};
};

// Where a hand wants to be: the wrist joint's world rotation and position.
struct HandFrame {
  glm::dmat3 rotation{1.0};
  WorldPoint wrist;
};

struct HandPlacement {
  // Fretting hand: its knuckle (MCP) line, relative to the board.
  double knuckle_height_mm = 30.0;   // above the board (fretboard z)
  double knuckle_outside_mm = 20.0;  // beyond string 1 (fretboard x past string 1)
  double palm_tilt_deg = 30.0;       // the hand's distal axis rises this much out of the board plane
  // Wrist flexion(+)/extension(-) blended from the strings played (the design's heuristic):
  // `high_strings_deg` when only string 1 is played, `low_strings_deg` when only string 6.
  double high_strings_deg = -10.0;
  double low_strings_deg = 15.0;
  // Plucking hand: its knuckle line above the strings over the sound hole.
  double pluck_y_fraction = 0.82;  // where the strings are plucked, fraction of scale length from the nut
  double pluck_knuckle_height_mm = 50.0;
  double pluck_knuckle_x_mm = -14.0;  // fretboard x of the middle MCP
};

class Scene {
 public:
  Scene(const Skeleton& skeleton, const Fretboard& board, const GuitarPlacement& guitar = {},
        const HandPlacement& hands = {});

  const Skeleton& skeleton() const { return *skeleton_; }
  const Fretboard& board() const { return *board_; }
  const HandPlacement& hands() const { return hands_; }
  const WorldFromFretboard& world_from_fretboard() const { return world_from_fretboard_; }
  WorldPoint to_world(const FretboardPoint& p) const { return world_from_fretboard_(p); }
  FretboardPoint to_fretboard(const WorldPoint& p) const { return fretboard_from_world_(p); }

  // The fretting hand with its index over fret `hand_fret` (real: fractional during a shift) and
  // the wrist blend b in [0, 1] (0 = high strings, 1 = low strings).
  HandFrame fretting_hand(double hand_fret, double blend) const;
  // Fretboard y of that hand's knuckle line's middle (over the middle of its four frets).
  double knuckle_y_mm(double hand_fret) const;
  HandFrame plucking_hand() const;
  // Where the elbow hangs (world direction from the shoulder).
  glm::dvec3 elbow_hint(Side side) const;

  // Fretboard y of a fractional fret position (d = L (1 - 2^(-n/12)), counted from the capo).
  double fret_y_mm(double fret) const;
  // Height of string s above the board at y (fretboard z, mm): the action rises from the nut to the
  // saddle.
  double string_height_mm(double y_mm) const;
  double pluck_y_mm() const { return hands_.pluck_y_fraction * board_->spec().scale_length_mm; }

 private:
  const Skeleton* skeleton_;
  const Fretboard* board_;
  HandPlacement hands_;
  WorldFromFretboard world_from_fretboard_;
  Transform<FretboardFrame, WorldFrame> fretboard_from_world_;
};

}  // namespace gtr::ik
