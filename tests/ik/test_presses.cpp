// ik::plan_presses (src/ik/presses.cpp): the fretting fingers' presses, planned on their own.
#include <gtest/gtest.h>

#include "gtr/ik/skeleton.h"
#include "motion_schedule.h"

namespace gtr::ik {
namespace {

struct Planned {
  MotionSchedule schedule;
  std::vector<Motion::FretTarget> targets;
};

// Notes (onset, string, fret, finger, barre), all in position 1, planned through the hand's shifts.
Planned presses_of(const std::vector<std::tuple<double, int, int, int, bool>>& notes, const MotionOptions& o = {}) {
  const Fretboard board;
  const Skeleton skeleton;
  const Scene scene(skeleton, board);
  Score score;
  fingering::Plan plan;
  for (const auto& [onset, string, fret, finger, barre] : notes) {
    Note n;
    n.onset_s = onset;
    n.duration_s = 0.3;
    n.pitch = board.pitch(string, fret);
    score.notes.push_back(n);
    fingering::NoteFingering f;
    f.string = string, f.fret = fret, f.finger = finger, f.hand_position = 1, f.barre = barre;
    plan.notes.push_back(f);
  }
  update_length(score);
  const auto events = fingering::group_events(score);
  Planned out;
  HandShifts shifts = plan_hand_shifts(score, plan, events, scene, skeleton, o);
  out.schedule.hand = std::move(shifts.hand);
  plan_presses(score, plan, events, shifts.event_arrival, board, scene, o, out.schedule, out.targets);
  return out;
}

TEST(PlanPresses, APressIsDownItsLeadBeforeTheOnsetAndEveryTargetHasItsPress) {
  const MotionOptions o;
  const Planned p = presses_of({{0.5, 2, 1, 1, false}, {1.0, 3, 2, 2, false}});
  ASSERT_EQ(p.targets.size(), 2u);
  ASSERT_EQ(p.schedule.fret_target_press.size(), 2u);
  for (std::size_t t = 0; t < 2; ++t) {
    const auto [finger, k] = p.schedule.fret_target_press[t];
    EXPECT_EQ(finger, p.targets[t].finger);
    const Press& press = p.schedule.presses[static_cast<std::size_t>(finger)][k];
    EXPECT_EQ(press.string, p.targets[t].string);
    EXPECT_NEAR(press.pressed_at, p.targets[t].onset_s - o.press_lead_s, 1e-12);
    EXPECT_NEAR(press.press_start, press.pressed_at - o.press_s, 1e-12);
    EXPECT_EQ(p.targets[t].pressed_at_s, press.pressed_at);
    EXPECT_GE(press.release_end - press.release_start, 0.0);
  }
}

TEST(PlanPresses, ABarreIsOnePressAndARepeatWithNoTimeToLiftIsHeldThrough) {
  // A barre at fret 1 over strings 1-3: one press of the index, on its lowest-pitched string.
  const Planned barre = presses_of({{0.5, 1, 1, 1, true}, {0.5, 2, 1, 1, true}, {0.5, 3, 1, 1, true}});
  ASSERT_EQ(barre.schedule.presses[1].size(), 1u);
  EXPECT_EQ(barre.schedule.presses[1][0].string, 3);
  EXPECT_EQ(barre.schedule.presses[1][0].targets.size(), 3u);
  for (const auto& [finger, k] : barre.schedule.fret_target_press) {
    EXPECT_EQ(finger, 1);
    EXPECT_EQ(k, 0u);
  }
  // The same note 60 ms apart: no time to lift and press again, so one press plays both.
  const Planned repeat = presses_of({{0.5, 2, 3, 3, false}, {0.56, 2, 3, 3, false}, {2.0, 2, 3, 3, false}});
  ASSERT_EQ(repeat.schedule.presses[3].size(), 2u);  // the third, with time to spare, is pressed again
  EXPECT_EQ(repeat.schedule.fret_target_press[0], repeat.schedule.fret_target_press[1]);
  EXPECT_EQ(repeat.schedule.fret_target_press[2].second, 1u);
  EXPECT_GE(repeat.schedule.presses[3][0].release_start, 0.56);
  MotionOptions lift;
  lift.hold_repeated_notes = false;
  EXPECT_EQ(presses_of({{0.5, 2, 3, 3, false}, {0.56, 2, 3, 3, false}}, lift).schedule.presses[3].size(), 2u);
}

}  // namespace
}  // namespace gtr::ik
