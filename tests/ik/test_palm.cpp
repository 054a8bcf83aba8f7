// ik's palm planner (src/ik/palm.cpp), seen through the Motion that runs it: where each wrist goes
// for the notes of an onset, when it gets there, and how fast it moves.
#include <gtest/gtest.h>

#include <memory>
#include <string>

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

// A passage with a stretch, a barre and a shift: the palm-turn search and the arm solves all run.
Passage memo_passage(bool variant) {
  Passage p;
  p.add(0.0, 3, 1, 1, 1, fingering::PluckFinger::kIndex);
  p.add(0.5, 6, 1, 1, 1, fingering::PluckFinger::kThumb);
  p.add(0.5, 1, 4, 4, 1, fingering::PluckFinger::kRing);
  for (int s = 1; s <= 6; ++s) {
    p.add(1.0, s, s == 3 ? 5 : 3, s == 3 ? 3 : 1, 3,
          s > 3 ? fingering::PluckFinger::kThumb : fingering::PluckFinger::kIndex);
    p.plan.notes.back().barre = s != 3;
  }
  p.add(1.4, 2, variant ? 8 : 5, variant ? 2 : 2, variant ? 7 : 4, fingering::PluckFinger::kMiddle);
  p.add(1.8, 1, 7, 4, 4, fingering::PluckFinger::kRing);
  return p;
}

// Every joint angle, the palm and the per-target solve outcomes, bit for bit.
void expect_same_motion(const Motion& a, const Motion& b, const std::string& what) {
  MotionFrame fa, fb;
  for (double t = 0.0; t < 2.6; t += 0.0125) {
    a.pose(t, fa), b.pose(t, fb);
    for (int j = 0; j < kJoints; ++j)
      for (int k = 0; k < 3; ++k)
        ASSERT_EQ(fa.pose.q[static_cast<std::size_t>(j)][static_cast<std::size_t>(k)],
                  fb.pose.q[static_cast<std::size_t>(j)][static_cast<std::size_t>(k)])
            << what << " at " << t << " s, joint " << j;
    for (int s = 0; s < 2; ++s)
      ASSERT_EQ(glm::length(a.palm_offset(static_cast<Side>(s), t).v - b.palm_offset(static_cast<Side>(s), t).v), 0.0)
          << what << " at " << t;
  }
  ASSERT_EQ(a.fret_targets().size(), b.fret_targets().size());
  for (std::size_t i = 0; i < a.fret_targets().size(); ++i) {
    EXPECT_EQ(a.fret_targets()[i].settled_miss_mm, b.fret_targets()[i].settled_miss_mm) << what << " target " << i;
    EXPECT_EQ(a.fret_targets()[i].palm_arrival_s, b.fret_targets()[i].palm_arrival_s) << what << " target " << i;
  }
}

TEST(SolveMemo, MotionsMadeWithAMemoAreTheMotionsMadeWithoutOne) {
  const Passage p = memo_passage(false), q = memo_passage(true);
  const Motion plain(p.score, p.plan, p.board), plain_q(q.score, q.plan, q.board);
  MotionOptions o;
  o.solve_memo = std::make_shared<SolveMemo>();
  const Motion first(p.score, p.plan, p.board, {}, o);
  expect_same_motion(plain, first, "first with the memo");
  const std::size_t hits_before = o.solve_memo->hits();
  // The same passage again, and one that differs from 1.4 s on: solves found, the same motion.
  const Motion again(p.score, p.plan, p.board, {}, o);
  EXPECT_GT(o.solve_memo->hits(), hits_before + 50) << "the second Motion found nothing in the memo";
  expect_same_motion(plain, again, "again with the memo");
  const Motion other(q.score, q.plan, q.board, {}, o);
  expect_same_motion(plain_q, other, "a variant with the memo");
  // A memo too small to hold a Motion's solves is emptied as it goes: still the same motion.
  MotionOptions tiny;
  tiny.solve_memo = std::make_shared<SolveMemo>(8);
  const Motion t1(p.score, p.plan, p.board, {}, tiny), t2(p.score, p.plan, p.board, {}, tiny);
  expect_same_motion(plain, t2, "with a tiny memo");
}

}  // namespace
}  // namespace gtr::ik
