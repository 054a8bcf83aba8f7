// The performance a window at a time: the stream's windows, taken one by one and dropped, give the
// events perform_streamed (render's path) gives; the hands hit what the whole-piece performance
// hits; a window's motion holds only its notes and their surroundings. (Not yet: no joint jumping
// where one window's hands hand over to the next; see the disabled test.)
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "gtr/core/builtin_piece.h"
#include "gtr/fingering/handrix.h"
#include "gtr/perform/rehearse.h"
#include "gtr/perform/stream.h"
#include "midi_piece.h"
#include "shared_data.h"

using namespace gtr;

namespace {

bool same(const SoundEvent& a, const SoundEvent& b) {
  return a.time_s == b.time_s && a.string == b.string && a.pitch == b.pitch && a.kind == b.kind && a.velocity == b.velocity;
}

// Every window of the stream, the motion of each kept only while it is the newest (as play does).
struct Walk {
  std::vector<SoundEvent> events;
  std::size_t hits = 0, notes = 0, windows = 0, max_targets = 0;
  double worst_seam_ratio = 0.0;  // fastest joint turn across a seam, over its limit
  std::string worst_seam;
};

Walk walk(const Score& score, const Fretboard& board, int rounds, const perform::StreamOptions& so) {
  const fingering::HandrixOptions o;
  perform::PerformanceStream stream(score, board, fingering::plan_window(score, board, o), o, rounds, {}, {}, {}, so);
  Walk w;
  perform::StreamChunk chunk;
  std::shared_ptr<const ik::Motion> previous;
  constexpr double kDt = 1.0 / 240.0;
  while (stream.next(chunk)) {
    ++w.windows;
    w.events.insert(w.events.end(), chunk.events.begin(), chunk.events.end());
    for (const perform::NoteOutcome& n : chunk.outcomes) w.hits += n.status == perform::NoteStatus::kHit, ++w.notes;
    EXPECT_EQ(chunk.outcomes.size(), chunk.end_note - chunk.first_note);
    for (const SoundEvent& e : chunk.events) {
      EXPECT_GE(e.time_s, chunk.from_s - 0.011);
      EXPECT_LT(e.time_s, chunk.to_s);
    }
    if (!chunk.motion) continue;
    w.max_targets = std::max(w.max_targets, chunk.motion->fret_targets().size());
    if (previous) {
      // The seam: the last frame of the previous window's hands, the first of this one's.
      const ik::Skeleton& s = chunk.motion->skeleton();
      const ik::MotionFrame before = previous->pose(chunk.from_s - kDt), after = chunk.motion->pose(chunk.from_s);
      for (int j = 1; j < ik::kJoints; ++j)
        for (int q = 0; q < s.joint(j).dof_count; ++q) {
          const auto J = static_cast<std::size_t>(j), Q = static_cast<std::size_t>(q);
          const double ratio = std::abs(after.pose.q[J][Q] - before.pose.q[J][Q]) / kDt / s.joint(j).max_speed_rad_s;
          if (ratio > w.worst_seam_ratio) {
            w.worst_seam_ratio = ratio;
            char at[96];
            std::snprintf(at, sizeof at, "%s dof %d at %.3f s", s.joint(j).name.c_str(), q, chunk.from_s);
            w.worst_seam = at;
          }
        }
    }
    previous = chunk.motion;  // the one before is dropped here
  }
  return w;
}

}  // namespace

TEST(Stream, WindowsTakenOneByOneGiveTheEventsRenderWrites) {
  const Fretboard board;
  const Score score = builtin_romance();
  perform::StreamOptions so;
  so.window_s = 3.0;
  const Walk w = walk(score, board, 6, so);
  const fingering::HandrixOptions o;
  const perform::Rehearsal offline = perform::perform_streamed(score, board, fingering::plan_window(score, board, o), o, 6, {}, {}, {}, so);
  ASSERT_EQ(w.events.size(), offline.performance.events.size());
  for (std::size_t i = 0; i < w.events.size(); ++i) EXPECT_TRUE(same(w.events[i], offline.performance.events[i])) << i;
  EXPECT_EQ(w.notes, score.notes.size());
  EXPECT_EQ(w.hits, score.notes.size()) << "the built-in piece, every note";
  EXPECT_EQ(offline.performance.summary.hits, score.notes.size());
  EXPECT_GE(w.windows, 5u);
  for (std::size_t i = 1; i < w.events.size(); ++i) EXPECT_LE(w.events[i - 1].time_s, w.events[i].time_s);
}

// One window of the whole piece is the whole-piece performance (perform::rehearse at 0 rounds):
// the same events.
TEST(Stream, OneWindowIsTheWholePiecePerformance) {
  const Fretboard board;
  const Score score = builtin_romance();
  perform::StreamOptions so;
  so.first_window_s = 1e6;
  const fingering::HandrixOptions o;
  const perform::Rehearsal streamed = perform::perform_streamed(score, board, fingering::plan_window(score, board, o), o, 0, {}, {}, {}, so);
  const perform::Rehearsal whole = perform::rehearse(score, board, fingering::Method::kWindow, o, 0);
  ASSERT_EQ(streamed.performance.events.size(), whole.performance.events.size());
  for (std::size_t i = 0; i < streamed.performance.events.size(); ++i)
    EXPECT_TRUE(same(streamed.performance.events[i], whole.performance.events[i])) << i;
}

// A long piece (the built-in piece four times, 2-second windows): each window's motion plans only
// its own notes and those around it, however long the piece (memory flat in its length), and the
// hands still hit what they hit in one piece.
Score four_romances() {
  Score score;
  const Score one = builtin_romance();
  for (int k = 0; k < 4; ++k)
    for (Note n : one.notes) n.onset_s += k * (one.length_s + 1.0), score.notes.push_back(n);
  sort_notes(score);
  update_length(score);
  return score;
}

TEST(Stream, AWindowsMotionHoldsOnlyItsSurroundings) {
  const Fretboard board;
  const Score score = four_romances();
  perform::StreamOptions so;
  so.window_s = 2.0;
  const Walk w = walk(score, board, 3, so);
  std::printf("%zu windows, fastest joint across a seam %.0f %% of its limit (%s), at most %zu fretted targets in a window\n",
              w.windows, 100 * w.worst_seam_ratio, w.worst_seam.c_str(), w.max_targets);
  EXPECT_GE(w.windows, 40u);
  EXPECT_LE(w.max_targets, 60u) << "a window's motion should hold a few seconds of notes";
  EXPECT_GE(w.hits + 4, w.notes);
}

// Not yet: where the next window's hands take over, no joint should turn faster than its limit
// between two frames at 240 fps. Each window's Motion is planned afresh from its notes and the
// notes around it, and an idle finger's anticipation (it hovers over its next target, however far
// ahead) reaches past the look-ahead: the fretting shoulder jumps at 33 s (691 % of its limit,
// 2026-12-24). Carrying the hands' state into the next window needs the planners (hand shifts,
// presses, palm) to start from a given state; until then `play` with its picture, `pose` and the
// video take the whole-piece motion.
TEST(Stream, DISABLED_NoJointJumpsAtASeam) {
  const Fretboard board;
  perform::StreamOptions so;
  so.window_s = 2.0;
  const Walk w = walk(four_romances(), board, 3, so);
  EXPECT_LE(w.worst_seam_ratio, 1.0) << w.worst_seam;
}

// A piece the hands miss in (ClassTab MIDI ff_28_06): window by window, rehearsal mends as the
// whole-piece rehearsal does, within a few notes.
TEST(Stream, RehearsalWindowByWindowMendsAsTheWholePieceDoes) {
  GTR_REQUIRE_SHARED(dir, "classtab-midi");
  const Fretboard board;
  const Score score = test::midi_piece(dir / "ff_28_06.mid", board);
  const fingering::HandrixOptions o;
  const perform::Rehearsal whole = perform::rehearse(score, board, fingering::Method::kWindow, o, 6);
  const perform::Rehearsal streamed = perform::perform_streamed(score, board, fingering::plan_window(score, board, o), o, 6);
  std::printf("ff_28_06: %zu hits streamed, %zu whole; first plan %zu and %zu\n", streamed.performance.summary.hits,
              whole.performance.summary.hits, streamed.first_hits, whole.first_hits);
  EXPECT_GE(streamed.performance.summary.hits + 3, whole.performance.summary.hits);
  EXPECT_GT(streamed.performance.summary.hits, streamed.first_hits);
}
