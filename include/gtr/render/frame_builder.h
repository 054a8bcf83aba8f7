// The adapter from the performance to the renderer's FrameInput: the guitarist's body, arms and
// hands from the IK pose (ik::Motion::pose(t) — the one source of truth for every drawn joint), the
// strings' vibration from the sounded events, the coming targets, hits and misses and the tab from
// the score and its fingering plan. Plain functions of their inputs: no GL, no state between frames.
#pragma once

#include <string>
#include <vector>

#include "gtr/core/score.h"
#include "gtr/core/sound_event.h"
#include "gtr/fingering/plan.h"
#include "gtr/ik/scene.h"
#include "gtr/ik/skeleton.h"
#include "gtr/render/frame_input.h"

namespace gtr::render {

// Where a sphere of radius r centred at p may be: never inside the fingerboard or the soundboard.
// A point in front of the board's footprint that sinks below z = r (fretboard frame) is lifted to
// z = r, so a fingertip stops on the surface. Points behind the neck (the thumb) are left alone.
glm::dvec3 keep_above_board(const ik::Scene& scene, const glm::dvec3& p_world_mm, double radius_mm);

// The seated guitarist: torso, head, legs, chair and footstool from the skeleton's fixed chest and
// seat, both arms and hands as capsules from the posed joints (`state`, forward kinematics of the
// pose). `fingertip_radius_mm` is the pad radius the motion posed the tips with (the tip point is
// the pad centre). Appends to out.capsules / out.spheres and sets out.fretting_hand_world_mm.
void add_guitarist(const ik::Scene& scene, const ik::PoseState& state, double fingertip_radius_mm, FrameInput& out);

struct HudInfo {
  std::string piece;      // title shown on the first line
  std::string skill;      // e.g. "intermediate"
  int lookahead = 0;      // W, notes; 0 = not shown
  std::string method;     // the fingering method
  double length_s = 0.0;  // the clock's total: the video's (the strings ringing out after the last
                          // note included); 0: the score's length, or the clock once past it
};

// Everything about the piece that does not depend on the pose, indexed once. Keeps pointers to
// score, plan and board: they must outlive it.
class PerformanceView {
 public:
  // `sounded`: what the strings were told to do (perform stage output), sorted by time. A note is
  // hit when its string was plucked at its pitch within `hit_window_s` of its onset.
  PerformanceView(const Score& score, const fingering::Plan& plan, const Fretboard& board,
                  std::vector<SoundEvent> sounded, HudInfo hud, double hit_window_s = 0.030);

  // Fills everything but the body: strings, targets (onsets within `target_lead_s`), marks, tab, HUD.
  void build(double t_s, FrameInput& out, double target_lead_s = 1.2) const;

  // Per score note: +1 hit, -1 missed.
  const std::vector<int>& outcomes() const { return outcome_; }
  // Replaces the matched outcomes with a verdict from elsewhere (the perform stage's report);
  // ignored unless it has one entry per score note.
  void set_outcomes(std::vector<int> outcomes) {
    if (outcomes.size() == outcome_.size()) outcome_ = std::move(outcomes);
  }
  // Streaming (`play` with its window): what a window sounded (after what was added before, by
  // time) and its notes' verdicts (+1 hit, -1 missed, from score note `first_note` on), as the
  // windows are performed.
  void add_sounded(const std::vector<SoundEvent>& events);
  void set_outcomes(std::size_t first_note, const std::vector<int>& outcomes);
  int hits_until(double t_s) const;
  int misses_until(double t_s) const;
  // The vibration of string s (1..6) at t from the sounded events (tests use it directly).
  StringVibration string_at(int string, double t_s) const;

 private:
  const Score* score_;
  const fingering::Plan* plan_;
  const Fretboard* board_;
  std::vector<SoundEvent> sounded_;
  std::array<std::vector<std::size_t>, kStrings> by_string_;  // indices into sounded_
  std::vector<int> outcome_;
  HudInfo hud_;
};

}  // namespace gtr::render
