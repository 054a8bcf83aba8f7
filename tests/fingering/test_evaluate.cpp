#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "gtr/core/error.h"
#include "gtr/fingering/evaluate.h"
#include "shared_data.h"

using namespace gtr;
using namespace gtr::fingering;
namespace fs = std::filesystem;

namespace {

// `guitarist eval ../shared/data/classtab` by note lengths (string %): the folder's real-length
// pieces, gap/ and legato/. The defaults were fitted on these pieces, so these are in-sample; the
// cross-validated figures of that fit are fitted::cv_* (fitted_model.h), pinned below as well.
struct Pinned {
  const char* lengths;
  double lowest, window, global, live;
};
constexpr Pinned kPinned[] = {
    {"real", 82.60, 86.19, 86.26, 85.01}, {"gap", 79.36, 83.01, 82.97, 81.60}, {"legato", 79.36, 83.08, 83.02, 81.61}};
constexpr double kPinnedWindowFinger = 58.90;  // window, fingered notes, real + gap pieces of the folder

fs::path write_temp(const std::string& name, const std::string& text) {
  const fs::path p = fs::temp_directory_path() / ("gtr_fing_" + std::to_string(::getpid()) + "_" + name);
  std::ofstream(p, std::ios::binary) << text;
  return p;
}

}  // namespace

TEST(Truth, ReadsTheCsvAndReportsTheLineOfABadRow) {
  const fs::path ok = write_temp("ok.csv", "onset_s,pitch,string,fret,finger\n0.000000,76,1,12,\n0.5,52,4,2,2\n");
  auto t = read_truth_csv(ok);
  ASSERT_EQ(t.size(), 2u);
  EXPECT_EQ(t[0].finger, -1);
  EXPECT_EQ(t[1].string, 4);
  EXPECT_EQ(t[1].finger, 2);
  const fs::path bad = write_temp("bad.csv", "onset_s,pitch,string,fret,finger\n0.0,76,1,12,\n0.5,52,9,2,2\n");
  try {
    read_truth_csv(bad);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(":3:"), std::string::npos) << e.what();
  }
  fs::remove(ok);
  fs::remove(bad);
}

TEST(Split, IsADeterministicHashOfTheName) {
  // FNV-1a 32 of "a" = 0xe40c292c (even), of "b" = 0xe70c2de5 (odd).
  EXPECT_EQ(split_of("a"), Split::kTune);
  EXPECT_EQ(split_of("b"), Split::kHeldOut);
  int held = 0;
  for (int i = 0; i < 1000; ++i) held += split_of("piece" + std::to_string(i)) == Split::kHeldOut;
  EXPECT_GT(held, 400);
  EXPECT_LT(held, 600);
}

TEST(Difficulty, FollowsTheFrettingTransformerFormula) {
  // 0/0 -> 1/3 (up 3, adjacent... strings 1 and 1: same): 0.5*3 + 0.25*3 + 0.25 = 2.5
  // 1/3 -> 3/1 (down 2, strings 1 and 3 not adjacent): 0.75*2 + 0.25*4 + 0.5 = 3.0
  DifficultySum d = fretting_difficulty({{1, 0}, {1, 3}, {3, 1}});
  EXPECT_EQ(d.pairs, 2);
  EXPECT_DOUBLE_EQ(d.sum, 5.5);
  EXPECT_DOUBLE_EQ(d.mean(), 2.75);
}

TEST(Score, CountsMatchesByOnsetAndPitch) {
  Score s;
  s.notes = {{0.0, 0.5, 64}, {0.5, 0.5, 60}};
  Plan p;
  p.notes = {{1, 0, 0}, {2, 1, 1}};
  std::vector<TruthNote> truth{{0.0, 64, 2, 5, 4}, {0.5, 60, 2, 1, 1}, {0.9, 50, 4, 0, -1}};
  Tally t = score_plan(s, p, truth);
  EXPECT_EQ(t.notes, 3);
  EXPECT_EQ(t.matched, 2);
  EXPECT_EQ(t.string_ok, 1);
  EXPECT_EQ(t.string_fret_ok, 1);
  EXPECT_EQ(t.fingered, 2);
  EXPECT_EQ(t.finger_ok, 1);
}

// Pins the evaluation on ../shared/data/classtab by kind of note lengths: a change that loses
// accuracy fails. Legato lengths (pedal, let-ring) must never push the fingering below lowest-fret.
TEST(ClassTab, FiguresByNoteLengthsDoNotFallBelowTheMeasured) {
  GTR_REQUIRE_SHARED(dir, "classtab");
  EvalOptions o;
  const double tol = 0.3;  // percentage points
  const auto lengths = piece_lengths(dir);
  const EvalResult main = evaluate_folder(dir, o);
  ASSERT_GE(main.pieces.size(), 270u);
  enum { kLowest, kWindow, kGlobal, kLive };
  EXPECT_GE(main.pooled_all()[kWindow].finger_pct(), kPinnedWindowFinger - tol);
  for (const Pinned& pin : kPinned) {
    std::vector<Tally> t;
    if (std::string(pin.lengths) == "real") {
      t.assign(o.methods.size(), Tally{});
      for (const PieceResult& p : main.pieces)
        if (lengths.count(p.name) && lengths.at(p.name) == "real")
          for (std::size_t m = 0; m < t.size(); ++m) t[m] += p.per_method[m];
      ASSERT_GE(t[kLowest].pieces, 100) << "index.csv names the real-length pieces";
    } else {
      ASSERT_TRUE(fs::is_directory(dir / pin.lengths)) << pin.lengths;
      t = evaluate_folder(dir / pin.lengths, o).pooled_all();
    }
    SCOPED_TRACE(pin.lengths);
    EXPECT_GE(t[kLowest].string_pct(), pin.lowest - tol);
    EXPECT_GE(t[kWindow].string_pct(), pin.window - tol);
    EXPECT_GE(t[kGlobal].string_pct(), pin.global - tol);
    EXPECT_GE(t[kLive].string_pct(), pin.live - tol);
    EXPECT_GE(t[kWindow].string_pct(), t[kLowest].string_pct() + 2.0) << "the default mode beats lowest-fret";
    EXPECT_GE(t[kLive].string_pct(), t[kLowest].string_pct()) << "even deciding each note on arrival";
  }
}

// The fit the defaults came from, on pieces each fold did not see: above lowest-fret on every kind
// of note lengths (a refit that loses accuracy fails here, before its defaults land).
TEST(ClassTab, TheDefaultsCrossValidatedFiguresBeatLowestFret) {
  for (const auto* cv : {&fitted::cv_real, &fitted::cv_gap, &fitted::cv_legato}) {
    EXPECT_GT((*cv)[0], 75.0) << "lowest-fret as measured";
    EXPECT_GE((*cv)[1], (*cv)[0] + 3.4) << "window";
    EXPECT_GE((*cv)[2], (*cv)[0] + 3.3) << "global";
  }
  for (double fingers : fitted::cv_fingers) EXPECT_GE(fingers, 59.7) << "the left hand's fingers, window mode";
}
