// The performance a window at a time: the stream's windows, taken one by one and dropped, give the
// events perform_streamed (render's path) gives; the hands hit what the whole-piece performance
// hits; a window's motion holds only its notes and their surroundings; no joint jumps where one
// window's hands hand over to the next.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <span>

#include "gtr/core/builtin_piece.h"
#include "gtr/core/hand_limits.h"
#include "gtr/fingering/handrix.h"
#include "gtr/ik/motion_sequence.h"
#include "gtr/perform/rehearse.h"
#include "gtr/perform/stream.h"
#include "midi_piece.h"
#include "repeated_piece.h"
#include "shared_data.h"

using namespace gtr;

namespace {

bool same(const SoundEvent& a, const SoundEvent& b) {
  return a.time_s == b.time_s && a.string == b.string && a.pitch == b.pitch && a.kind == b.kind &&
         a.velocity == b.velocity;
}

// Every window of the stream, the motion of each kept only while it is the newest (as play does).
struct Walk {
  std::vector<SoundEvent> events;
  std::size_t hits = 0, notes = 0, windows = 0, max_targets = 0;
  double worst_seam_ratio = 0.0;  // fastest joint turn across a seam, over its limit
  std::string worst_seam;
  double worst_tip_mm_s = 0.0;  // fastest fingertip across a seam and its lead-in
  double worst_added = 0.0;     // the most a seam adds to a joint's own speed, over its limit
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
    if (previous && previous != chunk.motion) {
      // The seam: the last frame of the previous window's hands, then this one's through its lead-in
      // (where the two motions are blended), frame by frame.
      ik::MotionSequence seam(previous);
      seam.add(chunk.from_s, chunk.motion);
      const ik::MotionSequence::SeamSpeed sp = seam.seam_speed(kDt);
      if (sp.ratio > w.worst_seam_ratio) {
        w.worst_seam_ratio = sp.ratio;
        char at[96];
        std::snprintf(at, sizeof at, "%s dof %d at %.3f s (seam %.3f s)",
                      chunk.motion->skeleton().joint(sp.joint).name.c_str(), sp.dof, sp.time_s, chunk.from_s);
        w.worst_seam = at;
      }
      w.worst_tip_mm_s = std::max(w.worst_tip_mm_s, sp.tip_mm_s);
      w.worst_added = std::max(w.worst_added, sp.added_ratio);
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
  const perform::Rehearsal offline =
      perform::perform_streamed(score, board, fingering::plan_window(score, board, o), o, 6, {}, {}, {}, so);
  ASSERT_EQ(w.events.size(), offline.performance.events.size());
  for (std::size_t i = 0; i < w.events.size(); ++i) EXPECT_TRUE(same(w.events[i], offline.performance.events[i])) << i;
  EXPECT_EQ(w.notes, score.notes.size());
  EXPECT_EQ(w.hits, score.notes.size()) << "the built-in piece, every note";
  EXPECT_EQ(offline.performance.summary.hits, score.notes.size());
  EXPECT_GE(w.windows, 5u);
  for (std::size_t i = 1; i < w.events.size(); ++i) EXPECT_LE(w.events[i - 1].time_s, w.events[i].time_s);
}

// The stream handing its events over and forgetting them (keep_events off, as a WAV render takes
// them): the same events reach the caller, each chunk's promise holds (nothing later comes before
// its horizon), and the summary scored chunk by chunk is the one scored over all the events.
TEST(Stream, ChunksHandedOverAndForgottenGiveTheSameEventsAndSummary) {
  const Fretboard board;
  // The built-in piece twice at 1.72 times its tempo: a too-fast shift the rehearsal mends.
  Score score = test::repeated_romance(2);
  for (Note& n : score.notes) n.onset_s /= 1.72, n.duration_s /= 1.72;
  update_length(score);
  perform::StreamOptions so;
  so.window_s = 2.5;
  const fingering::HandrixOptions o;
  const perform::Rehearsal kept =
      perform::perform_streamed(score, board, fingering::plan_window(score, board, o), o, 6, {}, {}, {}, so);
  so.keep_events = false;
  std::vector<SoundEvent> handed;
  std::vector<perform::NoteOutcome> outcomes;
  double horizon = -1e300;
  std::size_t chunks = 0;
  const perform::Rehearsal dropped = perform::perform_streamed(
      score, board, fingering::plan_window(score, board, o), o, 6, {}, {}, {}, so, [&](const perform::StreamChunk& c) {
        ++chunks;
        for (const SoundEvent& e : c.events) EXPECT_GE(e.time_s, horizon);
        for (const SoundEvent& e : c.events) EXPECT_LT(e.time_s, c.events_until_s);
        horizon = c.events_until_s;
        handed.insert(handed.end(), c.events.begin(), c.events.end());
        outcomes.insert(outcomes.end(), c.outcomes.begin(), c.outcomes.end());
      });
  // The outcomes the record returns (the stream's own) are those the chunks handed over.
  ASSERT_EQ(dropped.performance.notes.size(), outcomes.size());
  for (std::size_t i = 0; i < outcomes.size(); ++i) {
    EXPECT_EQ(dropped.performance.notes[i].status, outcomes[i].status) << i;
    EXPECT_EQ(dropped.performance.notes[i].sounded_onset_s, outcomes[i].sounded_onset_s) << i;
    EXPECT_EQ(dropped.performance.notes[i].fingertip_error_mm, outcomes[i].fingertip_error_mm) << i;
  }
  EXPECT_LT(kept.first_hits, score.notes.size()) << "rehearsal had misses to mend";
  EXPECT_TRUE(dropped.performance.events.empty());
  EXPECT_GE(chunks, 8u);
  ASSERT_EQ(handed.size(), kept.performance.events.size());
  for (std::size_t i = 0; i < handed.size(); ++i) EXPECT_TRUE(same(handed[i], kept.performance.events[i])) << i;
  const perform::Summary whole =
      perform::score_events(score, kept.performance.events, perform::PerformOptions{}.onset_tolerance_s);
  const perform::Summary& a = dropped.performance.summary;
  EXPECT_EQ(a.sounded, whole.sounded);
  EXPECT_EQ(a.precision, whole.precision);
  EXPECT_EQ(a.recall, whole.recall);
  EXPECT_EQ(a.f1, whole.f1);
  EXPECT_EQ(a.hits, kept.performance.summary.hits);
  EXPECT_EQ(dropped.plan.notes.size(), score.notes.size());
}

// score_events a stretch at a time matches what it matches over the whole list, wherever the
// stretches end (a note waits for every pluck its window may take).
TEST(Stream, TheScoreOfEventsAStretchAtATimeIsTheWholeListsScore) {
  Score score;
  std::vector<SoundEvent> events;
  for (int k = 0; k < 20000; ++k) {
    Note n;
    n.onset_s = 0.05 * k;
    n.pitch = 50 + k % 7;
    score.notes.push_back(n);
    // Most on time, some late, some on the wrong pitch, some muted, a few missing.
    if (k % 11 == 5) continue;
    const double t = n.onset_s + (k % 5 == 1 ? 0.049 : k % 13 == 2 ? 0.08 : 0.003);
    events.push_back(
        {t, 1, k % 17 == 3 ? n.pitch + 1 : n.pitch, 0.5f, k % 19 == 4 ? SoundKind::kMute : SoundKind::kPluck});
    events.push_back({t + 0.02, 1, n.pitch, 0.0f, SoundKind::kDamp});
  }
  std::stable_sort(events.begin(), events.end(),
                   [](const SoundEvent& a, const SoundEvent& b) { return a.time_s < b.time_s; });
  const perform::Summary whole = perform::score_events(score, events, 0.05);
  for (double stretch : {0.01, 0.37, 50.0}) {
    perform::EventScorer scorer(score, 0.05);
    std::size_t next = 0;
    for (double until = stretch; next < events.size(); until += stretch) {
      const std::size_t begin = next;
      while (next < events.size() && events[next].time_s < until) ++next;
      scorer.add(std::span<const SoundEvent>(events).subspan(begin, next - begin), until);
    }
    const perform::Summary s = scorer.finish();
    EXPECT_EQ(s.hits, whole.hits) << stretch;
    EXPECT_EQ(s.sounded, whole.sounded);
    EXPECT_EQ(s.f1, whole.f1);
  }
  EXPECT_GT(whole.hits, 15000u);
  EXPECT_LT(whole.hits, 19000u);
}

// One window of the whole piece is the whole-piece performance (perform::rehearse at 0 rounds):
// the same events.
TEST(Stream, OneWindowIsTheWholePiecePerformance) {
  const Fretboard board;
  const Score score = builtin_romance();
  perform::StreamOptions so;
  so.first_window_s = 1e6;
  so.first_window_events = 0;
  const fingering::HandrixOptions o;
  const perform::Rehearsal streamed =
      perform::perform_streamed(score, board, fingering::plan_window(score, board, o), o, 0, {}, {}, {}, so);
  const perform::Rehearsal whole = perform::rehearse(score, board, fingering::Method::kWindow, o, 0);
  ASSERT_EQ(streamed.performance.events.size(), whole.performance.events.size());
  for (std::size_t i = 0; i < streamed.performance.events.size(); ++i)
    EXPECT_TRUE(same(streamed.performance.events[i], whole.performance.events[i])) << i;
}

// The first window (what the first sound waits for) holds at most first_window_events events and
// first_window_s from the first note (a piece may open with a rest); each later one is at most
// `growth` times as long as the one before, up to window_s, so a window is performed in the time
// the one before takes to play.
TEST(Stream, TheFirstWindowHoldsAFewEventsAndTheLaterOnesGrow) {
  const Fretboard board;
  Score score = test::repeated_romance(2);
  for (Note& n : score.notes) n.onset_s += 2.5;  // a rest first
  update_length(score);
  const fingering::HandrixOptions o;
  const auto events = fingering::group_events(score, o.chord_tolerance_s);
  perform::StreamOptions so;
  so.window_s = 6.0;
  ASSERT_EQ(so.first_window_events, 3u);
  ASSERT_EQ(so.growth, 2.0);
  perform::PerformanceStream stream(score, board, fingering::plan_window(score, board, o), o, 6, {}, {}, {}, so);
  std::vector<perform::StreamChunk> chunks;
  for (perform::StreamChunk c; stream.next(c);) chunks.push_back(std::move(c));
  ASSERT_GE(chunks.size(), 5u);
  // The first: the first three events, to the fourth's onset (the built-in piece's first second holds more).
  EXPECT_EQ(chunks[0].from_s, 0.0);
  EXPECT_EQ(chunks[0].first_note, 0u);
  EXPECT_EQ(chunks[0].end_note, events[3].front());
  EXPECT_EQ(chunks[0].to_s, score.notes[events[3].front()].onset_s);
  EXPECT_LT(chunks[0].to_s, score.notes.front().onset_s + so.first_window_s);
  double last = chunks[0].to_s - score.notes.front().onset_s;
  bool reached = false;
  for (std::size_t k = 1; k + 1 < chunks.size(); ++k) {
    const double length = chunks[k].to_s - chunks[k].from_s;
    EXPECT_EQ(chunks[k].from_s, chunks[k - 1].to_s) << k;
    EXPECT_NEAR(length, std::min(so.window_s, so.growth * last), 1e-9) << k;
    reached = reached || std::abs(length - so.window_s) < 1e-9;
    last = length;
  }
  EXPECT_TRUE(reached) << "the windows grow to window_s";
  EXPECT_EQ(chunks.back().end_note, score.notes.size());
  // growth 0: every later window window_s at once.
  so.growth = 0.0;
  perform::PerformanceStream flat(score, board, fingering::plan_window(score, board, o), o, 0, {}, {}, {}, so);
  perform::StreamChunk c;
  ASSERT_TRUE(flat.next(c));
  ASSERT_TRUE(flat.next(c));
  EXPECT_NEAR(c.to_s - c.from_s, so.window_s, 1e-9);
}

// A long piece (the built-in piece four times, 2-second windows): each window's motion plans only
// its own notes and those around it, however long the piece (memory flat in its length), and the
// hands still hit what they hit in one piece.
Score four_romances() { return test::repeated_romance(4); }

TEST(Stream, AWindowsMotionHoldsOnlyItsSurroundings) {
  const Fretboard board;
  const Score score = four_romances();
  perform::StreamOptions so;
  so.window_s = 2.0;
  const Walk w = walk(score, board, 3, so);
  std::printf(
      "%zu windows, fastest joint across a seam %.0f %% of its limit (%s), at most %zu fretted targets in a window\n",
      w.windows, 100 * w.worst_seam_ratio, w.worst_seam.c_str(), w.max_targets);
  EXPECT_GE(w.windows, 40u);
  EXPECT_LE(w.max_targets, 60u) << "a window's motion should hold a few seconds of notes";
  EXPECT_GE(w.hits + 4, w.notes);
}

// Where the next window's hands take over, no joint turns faster than its limit between two
// frames at 240 fps, at the seam or through the lead-in that blends the last window's pose into
// this one's (ik::Motion::take_over_from). Each window's Motion is planned afresh from its notes
// and the notes around it, and an idle finger's anticipation (it hovers over its next target,
// however far ahead) reaches past the look-ahead: without the lead-in the fretting shoulder jumped
// at 33 s (691 % of its limit, 2026-12-24). No fingertip moves faster than the hand and a finger
// together may (HandLimits: 1,500 + 1,000 mm/s). The seam itself adds at most the lead-in's share
// of a joint's limit to what the windows' own motions do there.
TEST(Stream, NoJointJumpsAtASeam) {
  const Fretboard board;
  perform::StreamOptions so;
  so.window_s = 2.0;
  const Walk w = walk(four_romances(), board, 3, so);
  std::printf(
      "fastest joint across a seam %.0f %% of its limit (%s); fastest fingertip %.0f mm/s; a seam adds at most %.0f "
      "%%\n",
      100 * w.worst_seam_ratio, w.worst_seam.c_str(), w.worst_tip_mm_s, 100 * w.worst_added);
  EXPECT_LE(w.worst_seam_ratio, 1.0) << w.worst_seam;
  EXPECT_LE(w.worst_added, ik::Motion::kLeadInSpeedShare + 1e-6);
  const HandLimits limits;
  EXPECT_LE(w.worst_tip_mm_s, limits.hand_speed_mm_s + limits.finger_speed_mm_s);
}

// A piece the hands miss in (ClassTab MIDI ff_28_06): window by window, rehearsal mends as the
// whole-piece rehearsal does, within a few notes.
TEST(Stream, RehearsalWindowByWindowMendsAsTheWholePieceDoes) {
  GTR_REQUIRE_SHARED(dir, "classtab-midi");
  const Fretboard board;
  const Score score = test::midi_piece(dir / "ff_28_06.mid", board);
  const fingering::HandrixOptions o;
  const perform::Rehearsal whole = perform::rehearse(score, board, fingering::Method::kWindow, o, 6);
  const perform::Rehearsal streamed =
      perform::perform_streamed(score, board, fingering::plan_window(score, board, o), o, 6);
  std::printf("ff_28_06: %zu hits streamed, %zu whole; first plan %zu and %zu\n", streamed.performance.summary.hits,
              whole.performance.summary.hits, streamed.first_hits, whole.first_hits);
  EXPECT_GE(streamed.performance.summary.hits + 3, whole.performance.summary.hits);
  EXPECT_GT(streamed.performance.summary.hits, streamed.first_hits);
}

// Aguado's study (Nuevo método, part 2, ex. 7) as its tab fingers it: the first window ends at
// 0.75 s, the second at 1.5 s, and the open G of 1.5 s crosses its string 11.7 ms before its onset,
// sooner than the seam's margin that the second chunk's events were handed out up to. It sounds
// at the seam: every chunk's events lie at or after what the one before promised (the render
// refused the piece: "an event at 1.488321 s, out of order").
TEST(Stream, AStrokeEarlierThanTheSeamsMarginSoundsAtTheSeam) {
  const Fretboard board;
  struct Written {
    double onset_s, duration_s;
    int pitch, string, fret, finger, position;
    char pluck;
  };
  const Written tab[] = {{0.0, 0.25, 64, 1, 0, 0, 1, 'a'},      {0.0, 0.25, 60, 2, 1, 1, 1, 'm'},
                         {0.0, 0.25, 48, 5, 3, 3, 1, 'p'},      {0.25, 0.1875, 48, 5, 3, 3, 1, 'p'},
                         {0.4375, 0.0625, 47, 5, 2, 2, 1, 'p'}, {0.5, 0.25, 48, 5, 3, 3, 1, 'p'},
                         {0.75, 0.1875, 64, 1, 0, 0, 1, 'a'},   {0.75, 0.1875, 60, 2, 1, 1, 1, 'm'},
                         {0.75, 0.1875, 48, 5, 3, 3, 1, 'p'},   {0.9375, 0.0625, 52, 4, 2, 2, 1, 'p'},
                         {1.0, 0.25, 64, 1, 0, 0, 1, 'a'},      {1.0, 0.25, 60, 2, 1, 1, 1, 'm'},
                         {1.0, 0.25, 55, 3, 0, 0, 1, 'i'},      {1.25, 0.1875, 55, 3, 0, 0, 1, 'i'},
                         {1.4375, 0.0625, 54, 4, 4, 4, 1, 'p'}, {1.5, 0.25, 55, 3, 0, 0, 1, 'i'},
                         {1.75, 0.25, 65, 1, 1, 1, 1, 'a'},     {1.75, 0.25, 62, 2, 3, 3, 1, 'm'},
                         {1.75, 0.25, 55, 3, 0, 0, 1, 'i'},     {2.0, 0.1875, 53, 4, 3, 3, 1, 'p'},
                         {2.1875, 0.0625, 52, 4, 2, 2, 1, 'p'}, {2.25, 0.25, 50, 4, 0, 0, 1, 'p'}};
  Score score;
  fingering::Plan plan;
  plan.method = fingering::Method::kGiven;
  for (const Written& w : tab) {
    score.notes.push_back({w.onset_s, w.duration_s, w.pitch, 80});
    fingering::NoteFingering f;
    f.string = w.string, f.fret = w.fret, f.finger = w.finger, f.hand_position = w.position;
    f.pluck = static_cast<fingering::PluckFinger>(w.pluck);
    plan.notes.push_back(f);
  }
  const fingering::HandrixOptions o;
  perform::StreamOptions so;
  so.keep_events = false;
  perform::PerformanceStream stream(score, board, plan, o, 0, {}, {}, {}, so);
  perform::StreamChunk chunk;
  double promised = -std::numeric_limits<double>::infinity(), last = promised;
  std::size_t events = 0;
  while (stream.next(chunk)) {
    for (const SoundEvent& e : chunk.events) {
      EXPECT_GE(e.time_s, promised) << "an event before what the last chunk promised, at " << e.time_s << " s";
      EXPECT_GE(e.time_s, last);
      last = e.time_s;
      ++events;
    }
    promised = chunk.events_until_s;
  }
  EXPECT_GE(events, score.notes.size());
}
