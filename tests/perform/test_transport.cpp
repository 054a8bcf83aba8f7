#include <gtest/gtest.h>

#include "gtr/perform/transport.h"

using namespace gtr;
using namespace gtr::perform;

namespace {

std::vector<SoundEvent> four_notes() {
  return {{0.0, 1, 64, 0.5f, SoundKind::kPluck},
          {1.0, 2, 60, 0.5f, SoundKind::kPluck},
          {2.0, 3, 55, 0.5f, SoundKind::kPluck},
          {3.0, 4, 50, 0.5f, SoundKind::kPluck}};
}

bool time_ordered(const std::vector<SoundEvent>& v) {
  for (std::size_t i = 1; i < v.size(); ++i)
    if (v[i].time_s < v[i - 1].time_s) return false;
  return true;
}

}  // namespace

TEST(Transport, EventsFallDueOnTheStreamClock) {
  auto ev = four_notes();
  Transport t(ev, 4.0);
  t.start(10.0);
  std::vector<SoundEvent> out;
  t.take_due(11.5, out);
  ASSERT_EQ(out.size(), 2u);
  EXPECT_DOUBLE_EQ(out[0].time_s, 10.0);
  EXPECT_DOUBLE_EQ(out[1].time_s, 11.0);
  EXPECT_DOUBLE_EQ(t.piece_time(11.5), 1.5);
}

TEST(Transport, PauseDampsEveryStringAndHoldsPieceTime) {
  auto ev = four_notes();
  Transport t(ev, 4.0);
  t.start(0.0);
  std::vector<SoundEvent> out;
  t.take_due(1.5, out);
  t.pause(1.5, out);
  ASSERT_EQ(out.size(), 2u + 6u);
  for (std::size_t i = 2; i < out.size(); ++i) EXPECT_EQ(out[i].kind, SoundKind::kDamp);
  EXPECT_DOUBLE_EQ(t.piece_time(100.0), 1.5);
  t.take_due(100.0, out);
  EXPECT_EQ(out.size(), 8u);  // nothing while paused
  t.resume(5.0);
  t.take_due(5.6, out);  // the note at piece 2.0 is due at stream 5.5
  ASSERT_EQ(out.size(), 9u);
  EXPECT_DOUBLE_EQ(out.back().time_s, 5.5);
  EXPECT_TRUE(time_ordered(out));
}

TEST(Transport, SeekAndTempoKeepTheQueueTimeOrdered) {
  auto ev = four_notes();
  Transport t(ev, 4.0);
  t.start(0.0);
  std::vector<SoundEvent> out;
  t.take_due(2.2, out);   // handed out up to stream 2.0
  t.seek(0.5, 0.0, out);  // a seek requested "earlier" than what was handed out stays ordered
  t.set_tempo(2.0, 2.0);
  t.take_due(10.0, out);
  EXPECT_TRUE(time_ordered(out));
  // After the seek all four notes play again, twice as fast.
  std::size_t plucks = 0;
  for (const auto& e : out) plucks += e.kind == SoundKind::kPluck;
  EXPECT_EQ(plucks, 3u + 4u);
  EXPECT_DOUBLE_EQ(t.tempo(), 2.0);
  EXPECT_TRUE(t.finished(10.0));
}

// A chord's strokes cross their strings a hair before its onset, so a chord at 0 s has events at a
// negative piece time: seeking back to the start plays them again, as the start did.
TEST(Transport, SeekingBackToTheStartPlaysTheEventsBeforeZeroToo) {
  const std::vector<SoundEvent> ev = {{-0.00005, 6, 40, 0.5f, SoundKind::kPluck},
                                      {0.0, 5, 45, 0.5f, SoundKind::kPluck},
                                      {1.0, 1, 64, 0.5f, SoundKind::kPluck}};
  Transport t(ev, 2.0);
  t.start(0.0, -0.05);
  std::vector<SoundEvent> out;
  t.take_due(1.5, out);
  ASSERT_EQ(out.size(), 3u);
  out.clear();
  t.seek(1.5, -5.0, out);  // five seconds back from near the start: clamped to the piece's start
  t.take_due(10.0, out);
  std::size_t plucks = 0;
  for (const auto& e : out) plucks += e.kind == SoundKind::kPluck;
  EXPECT_EQ(plucks, 3u);
  EXPECT_TRUE(time_ordered(out));
}
