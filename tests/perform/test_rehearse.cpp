// Rehearsal: where the posed hands miss, the notes are fingered another way and played again; the
// take that hits the most is kept, and what it sounds is what its hands did.
#include <gtest/gtest.h>

#include "gtr/core/builtin_piece.h"
#include "gtr/core/error.h"
#include "gtr/fingering/handrix.h"
#include "gtr/midi/smf_reader.h"
#include "gtr/perform/rehearse.h"
#include "shared_data.h"
#include "trap_passage.h"

using namespace gtr;

namespace {

// B4, then B4 + G#4 + C#4 (C#4 has three places: strings 3, 4 and 5).
Score reverse_diagonal() {
  Score s;
  s.notes.push_back({0.0, 0.8, 71, 80});
  s.notes.push_back({0.857, 0.8, 71, 80});
  s.notes.push_back({0.857, 0.8, 68, 80});
  s.notes.push_back({0.857, 0.8, 61, 80});
  return s;
}

std::size_t misses(const perform::Performance& p) { return p.summary.notes - p.summary.hits; }

}  // namespace

TEST(Rehearse, AnAvoidedFingeringIsPricedSoTheOptimiserPlaysTheNoteAnotherWay) {
  const Fretboard board;
  const Score score = reverse_diagonal();
  fingering::HandrixOptions o;
  const fingering::Plan first = fingering::plan_window(score, board, o);
  const fingering::NoteFingering bad = first.notes[3];
  o.avoid.push_back({3, bad.string, bad.fret, bad.finger});
  for (const fingering::Plan& p : {fingering::plan_window(score, board, o), fingering::plan_global(score, board, o)}) {
    const fingering::NoteFingering& now = p.notes[3];
    EXPECT_FALSE(now.string == bad.string && now.fret == bad.fret && now.finger == bad.finger) << p.method;
    EXPECT_EQ(board.pitch(now.string, now.fret), 61) << p.method;
  }
  // Priced, not forbidden: with no other way to play it, the avoided way is still chosen.
  Score alone;
  alone.notes.push_back({0.0, 0.5, 40, 80});  // E2: only the open sixth string
  fingering::HandrixOptions only;
  only.avoid.push_back({0, 6, 0, 0});
  const fingering::Plan p = fingering::plan_window(alone, board, only);
  EXPECT_EQ(p.notes[0].string, 6);
  EXPECT_EQ(p.notes[0].fret, 0);
}

// ff_28_06.mid (ClassTab MIDI): the window plan's stretches the posed hand cannot make (index on
// string 1 fret 7 with the little finger on string 4 fret 11 at 13.7 s, and others): 44 misses
// when this was written, 8 after rehearsal.
TEST(Rehearse, StretchesTheHandCannotMakeAreFingeredAnotherWayAndThenHit) {
  GTR_REQUIRE_SHARED(dir, "classtab-midi");
  const Fretboard board;
  Score score = midi::read_smf_file((dir / "ff_28_06.mid").string());
  fit_to_range(score, board, OutOfRange::kTranspose, "ff_28_06.mid");
  const perform::Rehearsal plain = perform::rehearse(score, board, "window", {}, 0);
  EXPECT_EQ(plain.rounds_played, 1);
  const std::size_t before = misses(plain.performance);
  ASSERT_GE(before, 30u) << "the first plan was expected to miss its stretched chords";
  std::size_t out_of_reach = 0;
  for (const perform::NoteOutcome& o : plain.performance.notes) out_of_reach += o.cause == perform::MissCause::kOutOfReach;
  EXPECT_GE(out_of_reach, 30u);
  const perform::Rehearsal r = perform::rehearse(score, board, "window", {}, 4);
  EXPECT_EQ(r.first_hits, plain.performance.summary.hits);
  EXPECT_LE(misses(r.performance), before / 4) << "rehearsal mended too few: " << misses(r.performance) << " of " << before;
  EXPECT_GE(r.kept_round, 1);
  // What is reported is what the kept take's hands did: its plan and motion, judged again, agree.
  const perform::Performance again = perform::perform(score, r.plan, *r.motion, board);
  EXPECT_EQ(again.summary.hits, r.performance.summary.hits);
  ASSERT_EQ(again.events.size(), r.performance.events.size());
  for (std::size_t i = 0; i < again.events.size(); ++i) EXPECT_EQ(again.events[i].pitch, r.performance.events[i].pitch);
}

TEST(Rehearse, NoTakeIsKeptThatHitsLessThanTheFirst) {
  const Fretboard board;
  for (const Score& score : {test::trap_passage(), builtin_romance()}) {
    const perform::Rehearsal plain = perform::rehearse(score, board, "window", {}, 0);
    const perform::Rehearsal r = perform::rehearse(score, board, "window", {}, 3);
    EXPECT_GE(r.performance.summary.hits, plain.performance.summary.hits);
    EXPECT_EQ(r.first_hits, plain.performance.summary.hits);
    // The trap (F2 with G#5) has no other way to be played: it stays wrong whatever is rehearsed.
  }
}

TEST(Rehearse, RefusesWhatItCannotRehearse) {
  const Fretboard board;
  const Score score = reverse_diagonal();
  EXPECT_THROW(perform::rehearse(score, board, "lowest", {}, 2), InputError);
  EXPECT_THROW(perform::rehearse(score, board, "window", {}, -1), InputError);
  EXPECT_NO_THROW(perform::rehearse(score, board, "lowest", {}, 0));
}
