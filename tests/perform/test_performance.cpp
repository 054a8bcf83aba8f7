// The performance through the real hands: a passage no hand can play is heard wrong, in the audio,
// and the ordinary phrases around it are hit.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <sstream>

#include "gtr/core/builtin_piece.h"
#include "gtr/fingering/handrix.h"
#include "gtr/fingering/lowest_fret.h"
#include "gtr/ik/motion.h"
#include "gtr/perform/performance.h"
#include "gtr/perform/report.h"
#include "gtr/synth/guitar_synth.h"
#include "trap_passage.h"

using namespace gtr;
using test::trap_passage;

namespace {

// Energy of the fundamental of `pitch` and its 2nd harmonic in [t0, t0 + len) by Goertzel.
double pitch_energy(const std::vector<float>& x, double rate, double t0, double len, int pitch) {
  double total = 0.0;
  const double f0 = 440.0 * std::pow(2.0, (pitch - 69) / 12.0);
  for (int h = 1; h <= 2; ++h) {
    const double w = 2 * std::numbers::pi * f0 * h / rate;
    const double c = 2 * std::cos(w);
    double s1 = 0, s2 = 0;
    const auto a = static_cast<std::size_t>(t0 * rate),
               b = std::min(x.size(), static_cast<std::size_t>((t0 + len) * rate));
    for (std::size_t i = a; i < b; ++i) {
      const double s0 = x[i] + c * s1 - s2;
      s2 = s1;
      s1 = s0;
    }
    total += s1 * s1 + s2 * s2 - c * s1 * s2;
  }
  return total;
}

}  // namespace

TEST(Performance, ThePassageNoHandCanPlayIsHeardWrongAndTheRestIsHit) {
  Fretboard board;
  const Score score = trap_passage();
  const fingering::Plan plan = fingering::plan_window(score, board);
  ik::Motion motion(score, plan, board);
  const perform::Performance perf = perform::perform(score, plan, motion, board);
  ASSERT_EQ(perf.notes.size(), score.notes.size());

  std::size_t trap_misses = 0;
  std::vector<std::size_t> trap_indices;
  for (std::size_t i = 0; i < score.notes.size(); ++i) {
    const bool trap = score.notes[i].pitch == 41 || score.notes[i].pitch == 80;
    if (trap) {
      trap_indices.push_back(i);
      trap_misses += perf.notes[i].status != perform::NoteStatus::kHit;
      if (perf.notes[i].status != perform::NoteStatus::kHit) {
        EXPECT_NE(perf.notes[i].cause, perform::MissCause::kNone);
      }
    } else {
      EXPECT_EQ(perf.notes[i].status, perform::NoteStatus::kHit)
          << "ordinary note " << note_name(score.notes[i].pitch) << " at " << score.notes[i].onset_s
          << " s: " << perform::to_string(perf.notes[i].status) << " (" << perform::to_string(perf.notes[i].cause)
          << ")";
    }
  }
  ASSERT_EQ(trap_indices.size(), 2u);
  EXPECT_GE(trap_misses, 1u) << "one hand cannot hold fret 1 on string 6 and fret 16 on string 1";

  // What the listener hears: render the events and look at the trap's onset.
  synth::SynthConfig config;
  const auto audio = synth::render_offline(perf.events, config, 1.0);
  for (std::size_t i : trap_indices) {
    const perform::NoteOutcome& o = perf.notes[i];
    if (o.status == perform::NoteStatus::kHit) continue;
    const Note& n = score.notes[i];
    // The intended pitch is (nearly) absent: far below what a hit of it would give.
    Score alone;
    alone.notes = {n};
    std::vector<SoundEvent> hit{{n.onset_s, plan.notes[i].string, n.pitch, 90.0f / 127.0f, SoundKind::kPluck}};
    const auto reference = synth::render_offline(hit, config, 1.0);
    const double intended_if_hit = pitch_energy(reference, config.sample_rate, n.onset_s + 0.02, 0.3, n.pitch);
    const double intended_now = pitch_energy(audio, config.sample_rate, n.onset_s + 0.02, 0.3, n.pitch);
    EXPECT_LT(intended_now, 0.1 * intended_if_hit) << note_name(n.pitch) << " sounds although the hand missed it";
    if (o.sounded_pitch && !o.sounded_muted) {
      // The wrong note is really in the audio.
      const double wrong_now = pitch_energy(audio, config.sample_rate, n.onset_s + 0.02, 0.3, *o.sounded_pitch);
      EXPECT_GT(wrong_now, 5.0 * intended_now)
          << "the wrong pitch " << note_name(*o.sounded_pitch) << " is not audible";
    }
  }
  const std::string json = perform::report_json(score, plan, perf);
  EXPECT_NE(json.find("\"status\": \"wrong\""), std::string::npos);

  // The trap's chord is marked on its notes in the plan, so the report names them among the notes
  // the model cannot play as written (span too wide); no ordinary note is.
  std::size_t marked = 0;
  for (std::size_t i = 0; i < score.notes.size(); ++i) {
    const bool trap = score.notes[i].pitch == 41 || score.notes[i].pitch == 80;
    EXPECT_EQ(plan.notes[i].unplayable != fingering::Unplayable::kNone, trap) << i;
    const char* why = perform::cannot_play(plan.notes[i], perf.notes[i]);
    if (!trap) {
      EXPECT_EQ(why, nullptr) << i;
    } else if (why) {
      ++marked;
      EXPECT_STREQ(why, fingering::to_string(fingering::Unplayable::kSpan));
    }
  }
  EXPECT_EQ(marked, trap_misses);
  EXPECT_NE(json.find("\"cannot_play\": \"no hand can hold this chord (span too wide)"), std::string::npos);
}

TEST(Performance, TheBuiltInPieceIsPlayedAlmostEntirely) {
  Fretboard board;
  const Score score = builtin_romance();
  // The exact optimum of the fingering costs: every note is within the hands' reach and speed.
  {
    const fingering::Plan plan = fingering::plan_global(score, board);
    ik::Motion motion(score, plan, board);
    const perform::Performance perf = perform::perform(score, plan, motion, board);
    EXPECT_GE(perf.summary.recall, 0.99) << perf.summary.hits << " of " << perf.summary.notes << " hit (global)";
    EXPECT_GE(perf.summary.precision, 0.99);
  }
  // The window optimiser prices a shift that cannot be made in time (and looks ahead at it). With
  // the weights fitted to human tabs (2026-12-24) it plays every note but two, both too fast for
  // these hands: C4 at 14.524 s, and B2 on string 6 at 19.286 s (the players' position VII for the
  // B7 chord, 0.24 s after an A3 in second position). The hand-set weights played them all;
  // rehearsal (render's default) plays all 160: a too-fast miss also has the re-plan try the note
  // the hand shifted from another way (perform::failed_fingerings).
  {
    const fingering::Plan plan = fingering::plan_window(score, board);
    ik::Motion motion(score, plan, board);
    const perform::Performance perf = perform::perform(score, plan, motion, board);
    EXPECT_GE(perf.summary.hits + 2, perf.summary.notes)
        << perf.summary.hits << " of " << perf.summary.notes << " hit (window)";
    for (std::size_t i = 0; i < perf.notes.size(); ++i) {
      const double t = score.notes[i].onset_s;
      if (std::abs(t - 14.524) < 0.01 || std::abs(t - 19.286) < 0.01) continue;
      EXPECT_EQ(perf.notes[i].status, perform::NoteStatus::kHit) << "note " << i << " at " << t;
    }
  }
}

TEST(Performance, ReportHasOneEntryPerNoteWithTheContractFields) {
  Fretboard board;
  Score score;
  score.notes = {{0.0, 0.5, 64}, {0.5, 0.5, 59}};
  update_length(score);
  const fingering::Plan plan = fingering::plan_lowest_fret(score, board);
  ik::Motion motion(score, plan, board);
  const perform::Performance perf = perform::perform(score, plan, motion, board);
  const std::string json = perform::report_json(score, plan, perf);
  for (const char* key : {"\"onset_s\"", "\"pitch\"", "\"string\"", "\"fret\"", "\"finger\"", "\"status\"",
                          "\"sounded_pitch\"", "\"sounded_onset_s\"", "\"fingertip_error_mm\"", "\"cause\"",
                          "\"precision\"", "\"recall\"", "\"f1\"", "\"misses\""})
    EXPECT_NE(json.find(key), std::string::npos) << key;
  EXPECT_EQ(perf.summary.hits, 2u);
}

// Two voices meeting on C3 (string 5 fret 3, or string 6 fret 8: no hand spans both) inside an
// ordinary phrase: one string sounds the unison once, the other copy is missed with the reason the
// model cannot play it (kUnison: nothing of the hands' doing), and every other note is hit. Before
// unisons were played once, the plan stretched over both strings and the hands missed more.
TEST(Performance, AUnisonIsSoundedOnceAndItsCopyReportedAsAUnisonTheRestHit) {
  Fretboard board;
  Score score;
  const int phrase[] = {48, 52, 55, 60, 55, 52};
  double t = 0.0;
  for (int rep = 0; rep < 2; ++rep)
    for (int p : phrase) score.notes.push_back({t, 0.45, p, 80}), t += 0.5;
  const double unison_at = t;
  score.notes.push_back({t, 0.9, 48, 80});  // the unison, under a C4
  score.notes.push_back({t, 0.9, 48, 70});
  score.notes.push_back({t, 0.9, 60, 80});
  t += 1.0;
  for (int p : phrase) score.notes.push_back({t, 0.45, p, 80}), t += 0.5;
  sort_notes(score);
  const fingering::Plan plan = fingering::plan_window(score, board);
  EXPECT_TRUE(plan.warnings.empty()) << plan.warnings.front();
  ik::Motion motion(score, plan, board);
  const perform::Performance perf = perform::perform(score, plan, motion, board);
  std::size_t unison_hits = 0, unison_copies = 0;
  for (std::size_t i = 0; i < score.notes.size(); ++i) {
    const bool in_unison = score.notes[i].pitch == 48 && std::abs(score.notes[i].onset_s - unison_at) < 1e-6;
    if (in_unison) {
      unison_hits += perf.notes[i].status == perform::NoteStatus::kHit;
      if (perf.notes[i].status != perform::NoteStatus::kHit) {
        ++unison_copies;
        EXPECT_EQ(perf.notes[i].cause, perform::MissCause::kUnison);
        EXPECT_FALSE(perf.notes[i].sounded_pitch.has_value());
      }
      continue;
    }
    EXPECT_EQ(perf.notes[i].status, perform::NoteStatus::kHit)
        << note_name(score.notes[i].pitch) << " at " << score.notes[i].onset_s
        << " s: " << perform::to_string(perf.notes[i].status) << " (" << perform::to_string(perf.notes[i].cause) << ")";
  }
  EXPECT_EQ(unison_hits, 1u);
  EXPECT_EQ(unison_copies, 1u);
  // The report says which note the model cannot play as written, and why.
  const std::string json = perform::report_json(score, plan, perf);
  EXPECT_NE(json.find("\"cannot_play\": \"unison on one string\""), std::string::npos) << json.substr(0, 400);
  EXPECT_NE(json.find("\"cannot_play\": 1,"), std::string::npos);
  std::ostringstream text;
  perform::print_summary(text, score, plan, perf);
  EXPECT_NE(text.str().find("1 of the misses are notes the model cannot play as written: 1 unison on one string"),
            std::string::npos)
      << text.str();
}
