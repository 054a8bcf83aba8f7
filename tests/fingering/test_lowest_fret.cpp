#include <gtest/gtest.h>

#include "gtr/fingering/lowest_fret.h"

using namespace gtr;
using namespace gtr::fingering;

TEST(LowestFret, TakesTheLowestFretOnAFreeString) {
  Fretboard board;
  Score s;
  s.notes = {{0.0, 1, 64}, {1.0, 1, 59}, {2.0, 1, 60}};
  Plan p = plan_lowest_fret(s, board);
  ASSERT_EQ(p.notes.size(), 3u);
  EXPECT_EQ(p.notes[0].string, 1);
  EXPECT_EQ(p.notes[0].fret, 0);
  EXPECT_EQ(p.notes[0].finger, 0);
  EXPECT_EQ(p.notes[1].string, 2);
  EXPECT_EQ(p.notes[2].string, 2);
  EXPECT_EQ(p.notes[2].fret, 1);
  EXPECT_EQ(p.notes[2].finger, 1);
}

TEST(LowestFret, ChordNotesTakeDifferentStringsFromTheTopDown) {
  Fretboard board;
  Score s;
  // E4 and B3 and E4 again an octave lower... here E4 + E4 is impossible on one string: 64 then 59+5.
  s.notes = {{0.0, 1, 64}, {0.0, 1, 64}, {0.0, 1, 52}};
  Plan p = plan_lowest_fret(s, board);
  EXPECT_EQ(p.notes[0].string, 1);
  EXPECT_EQ(p.notes[1].string, 2);
  EXPECT_EQ(p.notes[1].fret, 5);
  EXPECT_EQ(p.notes[2].string, 4);
  EXPECT_EQ(p.notes[2].fret, 2);
  EXPECT_TRUE(p.warnings.empty());
}

TEST(LowestFret, AChordWithMoreNotesThanStringsWarns) {
  Fretboard board;
  Score s;
  for (int i = 0; i < 7; ++i) s.notes.push_back({0.0, 1, 64});
  Plan p = plan_lowest_fret(s, board);
  EXPECT_FALSE(p.warnings.empty());
  EXPECT_NE(p.warnings[0].find("E4"), std::string::npos);
}

TEST(Events, GroupsNotesWithTheSameOnset) {
  Score s;
  s.notes = {{0.0, 1, 64}, {0.0, 1, 60}, {0.5, 1, 62}};
  auto ev = group_events(s);
  ASSERT_EQ(ev.size(), 2u);
  EXPECT_EQ(ev[0].size(), 2u);
  EXPECT_EQ(ev[1].front(), 2u);
}
