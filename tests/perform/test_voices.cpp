#include <gtest/gtest.h>

#include "gtr/fingering/lowest_fret.h"
#include "gtr/perform/ideal_performance.h"
#include "gtr/perform/performance.h"
#include "voices.h"

using namespace gtr;
using namespace gtr::perform;

TEST(Voices, ADampOnlyStopsItsOwnNote) {
  // String 1: A from 0 to 2 s, B plucked at 1 s for 2 s: A's damp at 2 s must not cut B.
  std::vector<Sound> sounds{{{0.0, 1, 64, 0.5f, SoundKind::kPluck}, 2.0}, {{1.0, 1, 65, 0.5f, SoundKind::kPluck}, 3.0}};
  auto events = schedule_voices(sounds);
  ASSERT_EQ(events.size(), 3u);
  EXPECT_EQ(events[0].kind, SoundKind::kPluck);
  EXPECT_EQ(events[1].kind, SoundKind::kPluck);
  EXPECT_EQ(events[2].kind, SoundKind::kDamp);
  EXPECT_DOUBLE_EQ(events[2].time_s, 3.0);
}

TEST(Voices, ANoteEndingAsTheNextBeginsDoesNotCutIt) {
  std::vector<Sound> sounds{{{0.0, 2, 60, 0.5f, SoundKind::kPluck}, 1.0}, {{1.0, 2, 62, 0.5f, SoundKind::kPluck}, 2.0}};
  auto events = schedule_voices(sounds);
  ASSERT_EQ(events.size(), 4u);
  EXPECT_EQ(events[1].kind, SoundKind::kDamp);
  EXPECT_EQ(events[2].kind, SoundKind::kPluck);
  EXPECT_EQ(events[3].kind, SoundKind::kDamp);
}

TEST(Ideal, EveryPlannedNoteSoundsAtItsOnsetWithItsPitch) {
  Fretboard board;
  Score s;
  s.notes = {{0.0, 0.5, 64}, {0.5, 0.5, 60}, {0.5, 0.5, 48}};
  auto plan = fingering::plan_lowest_fret(s, board);
  auto events = ideal_performance(s, plan, board);
  Summary sum = score_events(s, events, 0.05);
  EXPECT_EQ(sum.hits, 3u);
  EXPECT_DOUBLE_EQ(sum.f1, 1.0);
}

TEST(Scoring, WrongPitchAndLateOnsetAreNotHits) {
  Score s;
  s.notes = {{0.0, 0.5, 64}, {1.0, 0.5, 60}};
  std::vector<SoundEvent> events{{0.0, 1, 64, 0.5f, SoundKind::kPluck},
                                 {1.0, 2, 61, 0.5f, SoundKind::kPluck},
                                 {1.2, 2, 60, 0.5f, SoundKind::kPluck}};
  Summary sum = score_events(s, events, 0.05);
  EXPECT_EQ(sum.hits, 1u);
  EXPECT_NEAR(sum.precision, 1.0 / 3.0, 1e-12);
  EXPECT_NEAR(sum.recall, 0.5, 1e-12);
}
