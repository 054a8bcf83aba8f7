// ik's palm planner (src/ik/palm.cpp), seen through the Motion that runs it: where each wrist goes
// for the notes of an onset, when it gets there, and how fast it moves.
#include <gtest/gtest.h>

#include "gtr/ik/motion.h"

namespace gtr::ik {
namespace {

struct Passage {
  Fretboard board;
  Score score;
  fingering::Plan plan;
  // A note and its fingering, all in position `hp`.
  void add(double t, int string, int fret, int finger, int hp, fingering::PluckFinger pluck) {
    Note n;
    n.onset_s = t;
    n.duration_s = 0.4;
    n.pitch = board.pitch(string, fret);
    score.notes.push_back(n);
    fingering::NoteFingering f;
    f.string = string, f.fret = fret, f.finger = finger, f.hand_position = hp, f.pluck = pluck;
    plan.notes.push_back(f);
    update_length(score);
  }
};

double largest_speed_mm_s(const Motion& m, Side side, double from, double to) {
  double top = 0.0;
  const double dt = 0.001;
  for (double t = from; t < to; t += dt)
    top = std::max(top, glm::length(m.palm_offset(side, t + dt).v - m.palm_offset(side, t).v) / dt);
  return top;
}

TEST(PlanPalm, OpenStringsLeaveTheFrettingPalmWhereTheHandPutsIt) {
  Passage p;
  for (int k = 0; k < 6; ++k) p.add(0.3 * k, 1 + k % 3, 0, 0, 0, fingering::PluckFinger::kIndex);
  const Motion m(p.score, p.plan, p.board);
  for (double t = 0.0; t < 2.0; t += 0.01) EXPECT_EQ(glm::length(m.palm_offset(Side::kLeft, t).v), 0.0) << t;
}

TEST(PlanPalm, AStretchedChordMovesTheWristInTimeAndNoFasterThanItsLimit) {
  // One note at fret 1, then a chord whose little finger reaches four frets up on the far string:
  // from the hand's own frame it does not reach, so the palm moves for it before the onset.
  Passage p;
  p.add(0.0, 3, 1, 1, 1, fingering::PluckFinger::kIndex);
  p.add(1.0, 6, 1, 1, 1, fingering::PluckFinger::kThumb);
  p.add(1.0, 1, 4, 4, 1, fingering::PluckFinger::kRing);
  const MotionOptions o;
  const Motion m(p.score, p.plan, p.board, {}, o);
  const double ready = 1.0 - o.press_lead_s;
  const double moved = glm::length(m.palm_offset(Side::kLeft, ready).v - m.palm_offset(Side::kLeft, 0.5).v);
  EXPECT_GT(moved, 5.0) << "the chord no longer needs the palm: the test lost its premise";
  for (const auto& t : m.fret_targets()) {
    if (t.onset_s < 0.5) continue;
    EXPECT_LE(t.palm_arrival_s, ready + 1e-9) << "string " << t.string;
    EXPECT_LT(t.settled_miss_mm, 0.6) << "string " << t.string << ": the placed palm does not bring it within reach";
  }
  EXPECT_LE(largest_speed_mm_s(m, Side::kLeft, 0.0, 1.5), 1.01 * o.limits.palm_speed_mm_s);
  // The plucking palm moves for the strokes too, no faster than the same limit.
  EXPECT_LE(largest_speed_mm_s(m, Side::kRight, 0.0, 1.5), 1.01 * o.limits.palm_speed_mm_s);
}

TEST(PlanPalm, ANoteRightAfterAChordIsPlacedForWithItAndThePalmDoesNotMoveBetween) {
  // A rolled chord: the little finger's note 30 ms after the others (less than palm_group_s).
  Passage p;
  p.add(0.5, 6, 1, 1, 1, fingering::PluckFinger::kThumb);
  p.add(0.5, 3, 2, 2, 1, fingering::PluckFinger::kIndex);
  p.add(0.53, 1, 4, 4, 1, fingering::PluckFinger::kMiddle);
  const MotionOptions o;
  const Motion m(p.score, p.plan, p.board, {}, o);
  const double from = 0.5 - o.press_lead_s, to = 0.53;
  EXPECT_NEAR(glm::length(m.palm_offset(Side::kLeft, to).v - m.palm_offset(Side::kLeft, from).v), 0.0, 1e-9);
  for (const auto& t : m.fret_targets()) EXPECT_LE(t.palm_arrival_s, from + 1e-9) << "string " << t.string;
  MotionOptions apart = o;
  apart.palm_group_s = 0.0;  // a placement per onset: the palm then moves between the two
  const Motion m2(p.score, p.plan, p.board, {}, apart);
  EXPECT_GT(glm::length(m2.palm_offset(Side::kLeft, to).v - m2.palm_offset(Side::kLeft, from).v), 0.1)
      << "the passage no longer needs the grouping";
}

}  // namespace
}  // namespace gtr::ik
