// ik::plan_strokes (src/ik/strokes.cpp): the plucking hand's strokes, planned on their own.
#include <gtest/gtest.h>

#include <cmath>

#include "gtr/ik/skeleton.h"
#include "motion_schedule.h"

namespace gtr::ik {
namespace {

Score chord_score(const std::vector<int>& pitches, double onset) {
  Score s;
  for (int p : pitches) {
    Note n;
    n.onset_s = onset;
    n.duration_s = 0.5;
    n.pitch = p;
    s.notes.push_back(n);
  }
  update_length(s);
  return s;
}

fingering::NoteFingering open_string(int string, fingering::PluckFinger pluck) {
  fingering::NoteFingering f;
  f.string = string;
  f.fret = 0;
  f.pluck = pluck;
  return f;
}

TEST(PlanStrokes, EachFingerCrossesItsStringAtTheOnsetFromEitherSide) {
  const Fretboard board;
  const Skeleton skeleton;
  const Scene scene(skeleton, board);
  const Score score = chord_score({40, 55, 59}, 1.0);
  fingering::Plan plan;
  plan.notes = {open_string(6, fingering::PluckFinger::kThumb), open_string(3, fingering::PluckFinger::kIndex),
                open_string(2, fingering::PluckFinger::kMiddle)};
  const MotionOptions o;
  const auto strokes = plan_strokes(score, plan, fingering::group_events(score), board, scene, o);
  ASSERT_EQ(strokes[0].size(), 1u);
  ASSERT_EQ(strokes[1].size(), 1u);
  ASSERT_EQ(strokes[2].size(), 1u);
  EXPECT_TRUE(strokes[3].empty());
  for (int f : {0, 1, 2}) {
    const Stroke& s = strokes[static_cast<std::size_t>(f)][0];
    ASSERT_EQ(s.string_count, 1);
    EXPECT_NEAR(s.cross_time[0], 1.0, 1e-12) << f;  // one string: crossed at its midpoint, the onset
    EXPECT_NEAR(s.end - s.start, o.stroke_s, 1e-12) << f;
    const double xs = board.string_x_mm(s.strings[0], s.y);
    // The thumb moves toward string 1 (+x), the fingers toward string 6.
    const double dir = f == 0 ? 1.0 : -1.0;
    EXPECT_NEAR(s.x0, xs - dir * o.stroke_half_width_mm, 1e-9) << f;
    EXPECT_NEAR(s.x1, xs + dir * o.stroke_half_width_mm, 1e-9) << f;
  }
  EXPECT_EQ(strokes[0][0].strings[0], 6);
  EXPECT_EQ(strokes[1][0].strings[0], 3);
  EXPECT_EQ(strokes[2][0].strings[0], 2);
}

TEST(PlanStrokes, OneFingerGivenFourStringsOfAChordSpreadsThemAndTheLastFingerStrums) {
  const Fretboard board;
  const Skeleton skeleton;
  const Scene scene(skeleton, board);
  const Score score = chord_score({50, 55, 59, 64}, 2.0);
  fingering::Plan plan;
  for (int s : {4, 3, 2, 1}) plan.notes.push_back(open_string(s, fingering::PluckFinger::kIndex));
  const MotionOptions o;
  const auto strokes = plan_strokes(score, plan, fingering::group_events(score), board, scene, o);
  // i on the lowest treble string, m the next, a the two highest (a strum toward string 6).
  ASSERT_EQ(strokes[1].size(), 1u);
  ASSERT_EQ(strokes[2].size(), 1u);
  ASSERT_EQ(strokes[3].size(), 1u);
  EXPECT_EQ(strokes[1][0].strings[0], 4);
  EXPECT_EQ(strokes[2][0].strings[0], 3);
  const Stroke& a = strokes[3][0];
  ASSERT_EQ(a.string_count, 2);
  EXPECT_EQ(a.strings[0], 1);
  EXPECT_EQ(a.strings[1], 2);
  EXPECT_NEAR(a.cross_time[0], 2.0, 1e-12);  // the first string at the onset
  EXPECT_GE(a.cross_time[1] - a.cross_time[0], o.strum_spread_s - 1e-9);
}

}  // namespace
}  // namespace gtr::ik
