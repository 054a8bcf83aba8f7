// ik::plan_hand_shifts (src/ik/hand_shifts.cpp): the fretting hand's shifts, planned on their own.
#include <gtest/gtest.h>

#include "gtr/ik/skeleton.h"
#include "motion_schedule.h"

namespace gtr::ik {
namespace {

struct Piece {
  Score score;
  fingering::Plan plan;
};

// One note per (onset, string, fret, hand position).
Piece piece(const std::vector<std::tuple<double, int, int, int>>& notes) {
  const Fretboard board;
  Piece p;
  for (const auto& [onset, string, fret, position] : notes) {
    Note n;
    n.onset_s = onset;
    n.duration_s = 0.2;
    n.pitch = board.pitch(string, fret);
    p.score.notes.push_back(n);
    fingering::NoteFingering f;
    f.string = string;
    f.fret = fret;
    f.finger = fret > 0 ? 1 : 0;
    f.hand_position = position;
    p.plan.notes.push_back(f);
  }
  update_length(p.score);
  return p;
}

TEST(PlanHandShifts, AShiftWithTimeArrivesBeforeItsNoteAsFastAsTheLimitsAllow) {
  const Fretboard board;
  const Skeleton skeleton;
  const Scene scene(skeleton, board);
  const MotionOptions o;
  const Piece p = piece({{0.0, 3, 1, 1}, {0.5, 3, 2, 2}, {2.0, 3, 7, 7}, {2.5, 3, 0, 7}});
  const auto events = fingering::group_events(p.score);
  const HandShifts s = plan_hand_shifts(p.score, p.plan, events, scene, skeleton, o);
  const auto& keys = s.hand.keys();
  ASSERT_EQ(keys.size(), 3u);  // placed at the first note, then two shifts; the open string keeps the hand
  EXPECT_EQ(keys[0].to.x, 1.0);
  const double lead = o.press_lead_s + std::max(0.0, o.press_s - o.press_during_shift_s);
  for (std::size_t k : {1u, 2u}) {
    const double onset = k == 1 ? 0.5 : 2.0;
    EXPECT_NEAR(keys[k].t1, onset - lead, 1e-12) << k;
    EXPECT_NEAR(keys[k].t1 - keys[k].t0,
                o.limits.shift_duration_s(scene.fret_y_mm(keys[k].to.x) - scene.fret_y_mm(keys[k].from.x)), 1e-12)
        << k;
    EXPECT_NEAR(s.event_arrival[k], keys[k].t1, 1e-12) << k;
  }
  EXPECT_EQ(keys[2].from.x, 2.0);
  EXPECT_EQ(keys[2].to.x, 7.0);
  EXPECT_EQ(s.event_arrival[3], -1e9);  // the open string waits for no hand (and moves none)
}

TEST(PlanHandShifts, AShiftWithoutTimeLeavesAfterThePreviousOnsetAndArrivesLate) {
  const Fretboard board;
  const Skeleton skeleton;
  const Scene scene(skeleton, board);
  const MotionOptions o;
  const Piece p = piece({{0.0, 3, 1, 1}, {0.05, 3, 9, 9}});
  const HandShifts s = plan_hand_shifts(p.score, p.plan, fingering::group_events(p.score), scene, skeleton, o);
  ASSERT_EQ(s.hand.keys().size(), 2u);
  const auto& k = s.hand.keys()[1];
  EXPECT_NEAR(k.t0, 0.0 + 0.02, 1e-12);  // the previous note is plucked before the hand leaves
  EXPECT_GT(k.t1, 0.05);                 // late: the fingers will press late
  EXPECT_NEAR(s.event_arrival[1], k.t1, 1e-12);
  // On its way the hand is between the two positions, on the minimum-jerk path.
  const double mid = 0.5 * (k.t0 + k.t1);
  EXPECT_NEAR(s.hand.at(mid, {}).x, 5.0, 1e-9);
}

}  // namespace
}  // namespace gtr::ik
