// The performance issue's trap passage (tests/perform/test_performance.cpp: an open-position phrase,
// then F2 + G#5, which no hand holds at once, then the phrase again) played by the simulated hands,
// rendered, and compared against its score: the comparison shows, at its onset, each wrong note the
// performance report names (expected and sounded pitch) and each note it reports missed, and
// nothing for the notes the hands hit.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "describe_comparison.h"
#include "gtr/compare/compare.h"
#include "gtr/fingering/handrix.h"
#include "gtr/ik/motion.h"
#include "gtr/perform/performance.h"
#include "gtr/synth/guitar_synth.h"
#include "trap_passage.h"

using namespace gtr;
using compare::ErrorKind;
using test::describe;
using test::trap_passage;

TEST(CompareTrap, TheWrongNotesThePerformanceReportsAreTheOnesComparedWrong) {
  const Fretboard board;
  const Score score = trap_passage();
  const fingering::Plan plan = fingering::plan_window(score, board);
  const ik::Motion motion(score, plan, board);
  const perform::Performance perf = perform::perform(score, plan, motion, board);
  ASSERT_EQ(perf.notes.size(), score.notes.size());
  compare::MonoAudio audio;
  audio.samples = synth::render_offline(perf.events, synth::SynthConfig{}, 1.0);
  compare::trim_silent_tail(audio);
  const auto c = compare::compare_to_score(audio, score);

  std::size_t reported = 0;  // notes the performance report names as not hit
  for (std::size_t i = 0; i < score.notes.size(); ++i) {
    const Note& n = score.notes[i];
    const perform::NoteOutcome& o = perf.notes[i];
    auto errors_here = [&](ErrorKind kind) {
      return std::count_if(c.errors.begin(), c.errors.end(), [&](const compare::NoteError& e) {
        return e.kind == kind && e.expected_pitch == n.pitch && std::abs(e.time_s - n.onset_s) < 1e-6;
      });
    };
    const std::string what = note_name(n.pitch) + " at " + std::to_string(n.onset_s) + " s, performed " +
                             perform::to_string(o.status) + ": " + describe(c);
    if (o.status == perform::NoteStatus::kHit) {
      EXPECT_EQ(errors_here(ErrorKind::kWrong) + errors_here(ErrorKind::kMissing), 0) << what;
      continue;
    }
    ++reported;
    if (o.status == perform::NoteStatus::kWrong && o.sounded_pitch && !o.sounded_muted && o.sounded_onset_s &&
        std::abs(*o.sounded_onset_s - n.onset_s) <= 0.04) {
      // The sounded pitch, named as what was found instead.
      const bool named = std::any_of(c.errors.begin(), c.errors.end(), [&](const compare::NoteError& e) {
        return e.kind == ErrorKind::kWrong && e.expected_pitch == n.pitch && e.found_pitch == *o.sounded_pitch &&
               std::abs(e.time_s - n.onset_s) < 1e-6;
      });
      EXPECT_TRUE(named) << "expected " << note_name(n.pitch) << " -> " << note_name(*o.sounded_pitch) << ": " << what;
    } else {
      // Missed, muted or late: the intended pitch is not heard at its onset.
      EXPECT_EQ(errors_here(ErrorKind::kWrong) + errors_here(ErrorKind::kMissing), 1) << what;
    }
  }
  EXPECT_GE(reported, 1u) << "the trap passage is meant to defeat the hands";
  // Nothing else: the errors are the reported notes' (a wrong note is one error), plus at most
  // one extra for a sound the hand made that belongs to no note.
  EXPECT_LE(c.errors.size(), reported + 1) << describe(c);
}
