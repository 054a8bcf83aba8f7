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

// Measured by `guitarist eval ../shared/data/classtab` on the rebuilt data (real and gap note
// lengths, 275 pieces); pinned below.
constexpr double kHeldLowestString = 79.30, kHeldWindowString = 80.41, kHeldWindowFinger = 55.94,
                 kHeldGlobalString = 81.57, kHeldLiveString = 74.34, kTuneWindowString = 81.00;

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

// Pins the evaluation on ../shared/data/classtab: a change that loses accuracy fails. The figures
// are those `guitarist eval ../shared/data/classtab` prints, less a small tolerance.
TEST(ClassTab, EvaluationFiguresDoNotFallBelowTheMeasured) {
  GTR_REQUIRE_SHARED(dir, "classtab");
  EvalOptions o;
  const EvalResult r = evaluate_folder(dir, o);
  ASSERT_GE(r.pieces.size(), 270u);
  const auto held = r.pooled(Split::kHeldOut), tune = r.pooled(Split::kTune);
  enum { kLowest, kWindow, kGlobal, kLive };
  const double tol = 0.3;  // percentage points
  for (const auto* part : {&held, &tune}) {
    EXPECT_GT((*part)[kLowest].matched, 30000);
    // The baseline is what it is; the default mode must beat it (by 1.1-1.6 points as measured).
    EXPECT_GE((*part)[kWindow].string_pct(), (*part)[kLowest].string_pct() + 0.8);
  }
  // Held-out figures (measured at the commit of this test; see the report).
  EXPECT_GE(held[kLowest].string_pct(), kHeldLowestString - tol);
  EXPECT_GE(held[kWindow].string_pct(), kHeldWindowString - tol);
  EXPECT_GE(held[kWindow].finger_pct(), kHeldWindowFinger - tol);
  EXPECT_GE(held[kGlobal].string_pct(), kHeldGlobalString - tol);
  EXPECT_GE(held[kLive].string_pct(), kHeldLiveString - tol);
  EXPECT_GE(tune[kWindow].string_pct(), kTuneWindowString - tol);
}
