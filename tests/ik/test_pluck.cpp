// Every planned stroke crosses its string at its onset (the bug where a thumb and a finger plucking
// together reported only the thumb's crossing), and what the hands do at that crossing is the planned
// note (the rule the perform stage applies: a crossing sounds the string, the fretting hand sets its
// pitch), on the built-in piece in every fingering mode and on real pieces at their written tempo.
#include <gtest/gtest.h>

#include <cstdio>
#include <string>

#include "gtr/core/builtin_piece.h"
#include "gtr/fingering/evaluate.h"
#include "gtr/fingering/handrix.h"
#include "gtr/ik/motion.h"
#include "gtr/midi/smf_reader.h"
#include "shared_data.h"

namespace gtr::ik {
namespace {

struct PluckFigures {
  std::size_t notes = 0, crossed = 0, right_pitch = 0;
};

PluckFigures check_plucks(const Score& score, const fingering::Plan& plan, const Fretboard& board,
                          const std::string& name) {
  const Motion m(score, plan, board);
  PluckFigures fig;
  for (std::size_t i = 0; i < score.notes.size() && i < plan.notes.size(); ++i) {
    ++fig.notes;
    const double t = score.notes[i].onset_s;
    const Crossings c = m.crossings(t - 0.005, t + 0.005);
    const Crossing* hit = nullptr;
    for (int k = 0; k < c.count; ++k) {
      const Crossing& x = c.items[static_cast<std::size_t>(k)];
      if (x.string == plan.notes[i].string && x.depth_mm >= 0.0 && std::abs(x.time_s - t) <= 0.002) hit = &x;
    }
    EXPECT_NE(hit, nullptr) << name << ": note " << i << " at " << t << " s, string " << plan.notes[i].string
                            << " finger " << static_cast<char>(plan.notes[i].pluck) << " not crossed at its onset";
    if (!hit) continue;
    ++fig.crossed;
    const StringContact sc = m.contact(hit->time_s).strings[static_cast<std::size_t>(hit->string - 1)];
    int pitch = board.open_pitch(hit->string);
    if (sc.state == PressState::kPressing) pitch = board.pitch(hit->string, sc.fret);
    fig.right_pitch += sc.state != PressState::kTouching && pitch == score.notes[i].pitch;
  }
  std::printf("%s: %zu notes, %zu crossed at their onset, %zu with the planned pitch (%.1f %%)\n", name.c_str(),
              fig.notes, fig.crossed, fig.right_pitch,
              100.0 * static_cast<double>(fig.right_pitch) / static_cast<double>(std::max<std::size_t>(1, fig.notes)));
  return fig;
}

fingering::Plan plan(fingering::Method method, const Score& score, const Fretboard& board) {
  return fingering::plan_with(method, score, board, fingering::HandrixOptions::preset(fingering::Skill::kIntermediate));
}

TEST(Pluck, ChordOfThumbAndFingerCrossesBothStrings) {
  // The built-in piece opens with B4 (string 1, 'a') over open E2 (string 6, 'p').
  const Score score = builtin_romance();
  const Fretboard board;
  const fingering::Plan p = plan(fingering::Method::kWindow, score, board);
  const Motion m(score, p, board);
  const Crossings c = m.crossings(-0.01, 0.01);
  bool s1 = false, s6 = false;
  for (int k = 0; k < c.count; ++k) {
    const Crossing& x = c.items[static_cast<std::size_t>(k)];
    EXPECT_GE(x.depth_mm, 0.0);
    s1 |= x.string == 1;
    s6 |= x.string == 6;
  }
  EXPECT_TRUE(s1) << "string 1 (finger a) not crossed at t = 0";
  EXPECT_TRUE(s6) << "string 6 (thumb) not crossed at t = 0";
}

TEST(Pluck, EveryStrokeOfTheBuiltInPieceCrossesItsString) {
  const Score score = builtin_romance();
  const Fretboard board;
  for (const fingering::Method method :
       {fingering::Method::kWindow, fingering::Method::kGlobal, fingering::Method::kLowest}) {
    const PluckFigures f =
        check_plucks(score, plan(method, score, board), board, std::string("romance/") + fingering::to_string(method));
    EXPECT_EQ(f.crossed, f.notes);
    // The few notes left are the plan's own: shifts too fast for the hand at this tempo (see the
    // ik_perform_sweep program for the list and causes).
    if (method != fingering::Method::kLowest) {
      EXPECT_GE(f.right_pitch * 100, f.notes * 98) << fingering::to_string(method);
    }
  }
}

TEST(Pluck, RealPiecesAtTheirWrittenTempo) {
  GTR_REQUIRE_SHARED(dir, "classtab-midi");
  const Fretboard board;
  // Two ordinary pieces (a cheap CI subset; the full sweep is bench/ik_perform_sweep).
  for (const char* file : {"carulli_op241_morceaux_progressifs_no13_in_a.mid", "carcassi_op60_no07_study_in_am.mid"}) {
    Score score = midi::read_smf_file((dir / file).string());
    fit_to_range(score, board, OutOfRange::kTranspose, file);
    const PluckFigures f = check_plucks(score, plan(fingering::Method::kWindow, score, board), board, file);
    EXPECT_EQ(f.crossed, f.notes) << file;
    EXPECT_GE(f.right_pitch * 100, f.notes * 99) << file;
  }
}

}  // namespace
}  // namespace gtr::ik
