#include <gtest/gtest.h>

#include "gtr/core/builtin_piece.h"
#include "gtr/core/guitar.h"
#include "gtr/core/score.h"

using namespace gtr;

TEST(Score, SortsByOnsetThenPitchDescending) {
  Score s;
  s.notes = {{1.0, 1, 60}, {0.0, 1, 50}, {0.0, 1, 70}};
  sort_notes(s);
  EXPECT_EQ(s.notes[0].pitch, 70);
  EXPECT_EQ(s.notes[1].pitch, 50);
  EXPECT_EQ(s.notes[2].pitch, 60);
}

TEST(Score, TempoScaling) {
  Score s;
  s.notes = {{1.0, 0.5, 60}};
  s.tempo = {{0.0, 100.0}};
  update_length(s);
  scale_tempo(s, 2.0);
  EXPECT_DOUBLE_EQ(s.notes[0].onset_s, 0.5);
  EXPECT_DOUBLE_EQ(s.notes[0].duration_s, 0.25);
  EXPECT_DOUBLE_EQ(s.tempo[0].bpm, 200.0);
  EXPECT_DOUBLE_EQ(s.length_s, 0.75);
}

TEST(BuiltinPiece, IsAGuitarPieceOfAtLeastFortyNotes) {
  Score s = builtin_romance();
  EXPECT_GE(s.notes.size(), 40u);
  Fretboard board;
  for (const Note& n : s.notes) {
    EXPECT_FALSE(board.candidates(n.pitch).empty()) << n.pitch;
    EXPECT_GT(n.duration_s, 0.0);
  }
  for (std::size_t i = 1; i < s.notes.size(); ++i) EXPECT_LE(s.notes[i - 1].onset_s, s.notes[i].onset_s);
  EXPECT_GT(s.length_s, 20.0);
}
