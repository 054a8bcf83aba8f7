#include <gtest/gtest.h>

#include <cmath>

#include "gtr/core/error.h"
#include "gtr/core/guitar.h"
#include "gtr/core/score.h"

using namespace gtr;

TEST(Guitar, FretPositionsFollowTheEqualTemperedRule) {
  Fretboard board;
  EXPECT_DOUBLE_EQ(board.fret_y_mm(0), 0.0);
  EXPECT_NEAR(board.fret_y_mm(12), 325.0, 1e-9);  // the octave is half the scale
  EXPECT_NEAR(board.fret_y_mm(1), 650.0 * (1 - std::pow(2.0, -1.0 / 12)), 1e-9);
  EXPECT_NEAR(board.fret_y_mm(1), 36.48, 0.01);
  for (int n = 1; n <= 20; ++n) EXPECT_GT(board.fret_y_mm(n), board.fret_y_mm(n - 1));
}

TEST(Guitar, ElectricPresetUsesItsScale) {
  Fretboard board(GuitarSpec::electric());
  EXPECT_NEAR(board.fret_y_mm(12), 647.7 / 2, 1e-9);
}

TEST(Guitar, StringsFanOutTowardTheBridgeAndStringOneIsOnPositiveX) {
  Fretboard board;
  EXPECT_NEAR(board.string_x_mm(1, 0) - board.string_x_mm(6, 0), 43.0, 1e-9);
  EXPECT_NEAR(board.string_x_mm(1, 650) - board.string_x_mm(6, 650), 58.0, 1e-9);
  EXPECT_GT(board.string_x_mm(1, 100), board.string_x_mm(2, 100));
}

TEST(Guitar, PressPointIsJustBehindTheFretWire) {
  Fretboard board;
  Vec2mm p = board.press_point(2, 5);
  EXPECT_LT(p.y, board.fret_y_mm(5));
  EXPECT_GT(p.y, board.fret_y_mm(4));
  EXPECT_GT(p.y, 0.5 * (board.fret_y_mm(4) + board.fret_y_mm(5)));
  EXPECT_DOUBLE_EQ(board.press_point(3, 0).y, 0.0);
}

TEST(Guitar, CandidatesOfAPitch) {
  Fretboard board;
  // E4 (64): string 1 open, string 2 fret 5, string 3 fret 9, string 4 fret 14, string 5 fret 19.
  auto c = board.candidates(64);
  ASSERT_EQ(c.size(), 5u);
  EXPECT_EQ(c[0], (StringFret{1, 0}));
  EXPECT_EQ(c[1], (StringFret{2, 5}));
  EXPECT_EQ(c[4], (StringFret{5, 19}));
  EXPECT_EQ(board.candidates(40).size(), 1u);  // low E: only string 6 open
  EXPECT_TRUE(board.candidates(39).empty());   // below the guitar
  EXPECT_EQ(board.highest_pitch(), 84);        // string 1 fret 20
  EXPECT_TRUE(board.candidates(85).empty());
}

TEST(Guitar, FretCountAndCapo) {
  GuitarSpec spec;
  spec.frets = 12;
  spec.capo = 2;
  Fretboard board(spec);
  EXPECT_EQ(board.max_fret(), 10);
  EXPECT_EQ(board.open_pitch(6), 42);
  EXPECT_EQ(board.pitch(1, 3), 64 + 2 + 3);
  EXPECT_TRUE(board.candidates(41).empty());
  EXPECT_EQ(board.lowest_pitch(), 42);
  EXPECT_NEAR(board.press_point(1, 0).y, board.fret_y_mm(2), 1e-9);  // open = at the capo
}

TEST(Tuning, ParsesNamesNumbersAndLetters) {
  EXPECT_EQ(Tuning::parse("E2,A2,D3,G3,B3,E4").open_pitch, Tuning::standard().open_pitch);
  EXPECT_EQ(Tuning::parse("40,45,50,55,59,64").open_pitch, Tuning::standard().open_pitch);
  Tuning drop_d = Tuning::parse("DADGBE");
  EXPECT_EQ(drop_d.open(6), 38);
  EXPECT_EQ(drop_d.open(1), 64);
  Tuning dadgad = Tuning::parse("DADGAD");
  EXPECT_EQ(dadgad.open(2), 57);
  EXPECT_EQ(dadgad.open(1), 62);
  EXPECT_EQ(Tuning::parse("D2, A2, D3, F#3, A3, D4").open(3), 54);
  EXPECT_EQ(Tuning::standard().to_string(), "E2,A2,D3,G3,B3,E4");
  EXPECT_THROW(Tuning::parse("E2,A2"), InputError);
  EXPECT_THROW(Tuning::parse("E2,A2,D3,G3,B3,X4"), InputError);
  EXPECT_THROW(Tuning::parse("hello"), InputError);
  EXPECT_THROW(Tuning::parse("400,45,50,55,59,64"), InputError);
}

TEST(Tuning, NoteNames) {
  EXPECT_EQ(parse_note_name("C4"), 60);
  EXPECT_EQ(parse_note_name("F#2"), 42);
  EXPECT_EQ(parse_note_name("Bb3"), 58);
  EXPECT_EQ(parse_note_name("C-1"), 0);
  EXPECT_FALSE(parse_note_name("H2"));
  EXPECT_FALSE(parse_note_name("C"));
  EXPECT_EQ(note_name(60), "C4");
  EXPECT_EQ(note_name(42), "F#2");
}

TEST(Range, TransposeSkipAndError) {
  Fretboard board;
  Score s;
  s.notes = {{0.0, 1.0, 30}, {1.0, 1.0, 64}, {2.0, 1.0, 100}};
  Score t = s;
  fit_to_range(t, board, OutOfRange::kTranspose, "x.mid");
  ASSERT_EQ(t.notes.size(), 3u);
  EXPECT_EQ(t.notes[0].pitch, 42);
  EXPECT_EQ(t.notes[2].pitch, 76);
  ASSERT_EQ(t.warnings.size(), 2u);
  EXPECT_NE(t.warnings[0].find("F#1"), std::string::npos);
  Score k = s;
  fit_to_range(k, board, OutOfRange::kSkip, "x.mid");
  EXPECT_EQ(k.notes.size(), 1u);
  Score e = s;
  try {
    fit_to_range(e, board, OutOfRange::kError, "x.mid");
    FAIL();
  } catch (const InputError& err) {
    EXPECT_NE(std::string(err.what()).find("x.mid"), std::string::npos);
  }
}

TEST(Guitar, ABadTuningNamesWhatWasParsedNotACommandLineFlag) {
  try {
    Tuning::parse("E2,X");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()).rfind("tuning: ", 0), 0u) << e.what();
  }
  try {
    Tuning::parse("E2,X", "--tuning");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()).rfind("--tuning: ", 0), 0u) << e.what();
  }
}
