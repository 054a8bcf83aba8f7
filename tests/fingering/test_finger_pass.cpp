// The finger pass: held shapes, their fingerings, the search under the fitted weights, the
// rehearsal's avoided fingers, and its fit.
#include <gtest/gtest.h>

#include <algorithm>
#include <initializer_list>
#include <utility>

#include "cost_model.h"
#include "finger_pass.h"
#include "gtr/fingering/fit.h"
#include "gtr/fingering/handrix.h"

using namespace gtr;
using namespace gtr::fingering;

namespace {

// A-minor arpeggio (A2 open, E3 on D fret 2, A3 on G fret 2, C4 on B fret 1, E4 open), `bars`
// times, eighths at `step_s`, then a C-major bar (G3 open, C3 on A fret 3, E3 on D fret 2, C4 on B fret 1).
struct Written {
  Score score;
  Plan plan;
};
Written a_minor_then_c(int bars, double step_s) {
  Written w;
  double t = 0.0;
  auto add = [&](int pitch, int string, int fret) {
    w.score.notes.push_back({t, step_s, pitch, 80});
    NoteFingering f;
    f.string = string, f.fret = fret, f.finger = fret > 0 ? 1 : 0;
    w.plan.notes.push_back(f);
    t += step_s;
  };
  for (int b = 0; b < bars; ++b) add(45, 5, 0), add(52, 4, 2), add(57, 3, 2), add(60, 2, 1), add(64, 1, 0);
  add(55, 3, 0), add(48, 5, 3), add(52, 4, 2), add(60, 2, 1);
  return w;
}

std::vector<std::vector<std::size_t>> one_note_events(const Score& s) {
  std::vector<std::vector<std::size_t>> ev;
  for (std::size_t i = 0; i < s.notes.size(); ++i) ev.push_back({i});
  return ev;
}

// A held shape of the given (string, fret) spots, one note on each.
detail::HeldShape shape_of(std::initializer_list<std::pair<int, int>> spots) {
  detail::HeldShape s;
  for (const auto& [string, fret] : spots) {
    s.string[static_cast<std::size_t>(s.n)] = static_cast<std::int8_t>(string);
    s.fret[static_cast<std::size_t>(s.n)] = static_cast<std::int8_t>(fret);
    ++s.n;
  }
  s.notes.resize(static_cast<std::size_t>(s.n));
  return s;
}

// The written plan's strings and frets fingered again by the pass under `o`.
Plan fingered(const Written& w, const HandrixOptions& o) {
  Plan plan = w.plan;
  const Fretboard board;
  const detail::CostModel model(board, o.hand);
  detail::assign_fingers(w.score, plan, one_note_events(w.score), model, o);
  return plan;
}

}  // namespace

TEST(FingerPass, AnArpeggioIsHeldAsOneShapeAndAChangedStringFretStartsTheNext) {
  const Written w = a_minor_then_c(2, 0.125);
  const auto shapes = detail::held_shapes(w.score, w.plan, one_note_events(w.score), 1.5);
  ASSERT_EQ(shapes.size(), 2u);
  EXPECT_EQ(shapes[0].n, 3);  // D 2, G 2, B 1: the open strings need no finger
  EXPECT_EQ(shapes[0].notes[0].size(), 2u) << "both bars' E3 on one spot";
  EXPECT_EQ(shapes[1].n, 3);  // the open G lets the shape go: A 3, D 2, B 1
  EXPECT_EQ(shapes[1].start_s, 11 * 0.125);
  // Held no longer than held_shape_s: at 0.5 s a shape, the same notes make three.
  EXPECT_EQ(detail::held_shapes(w.score, w.plan, one_note_events(w.score), 0.5).size(), 3u);
}

TEST(FingerPass, ShapeFingeringsFollowTheHandsOrderAndOfferTheBarre) {
  std::vector<detail::ShapeFingers> all;
  detail::shape_fingerings(shape_of({{4, 2}, {3, 2}, {2, 1}}), all);
  auto has = [](const std::vector<detail::ShapeFingers>& ways, std::array<std::int8_t, 4> fingers, int position) {
    return std::any_of(ways.begin(), ways.end(),
                       [&](const detail::ShapeFingers& w) { return w.finger == fingers && w.position == position; });
  };
  EXPECT_TRUE(has(all, {2, 3, 1, 0}, 1)) << "the A-minor shape in first position";
  EXPECT_FALSE(has(all, {2, 3, 1, 0}, 3)) << "no finger two frets from its rest";
  for (const auto& f : all) {
    EXPECT_LT(f[2], std::min(f[0], f[1])) << "the fret-1 note takes a lower finger than the fret-2 notes";
  }
  // Two spots on one fret: the index may lie across both.
  std::vector<detail::ShapeFingers> both;
  detail::shape_fingerings(shape_of({{3, 5}, {1, 5}}), both);
  EXPECT_TRUE(has(both, {1, 1, 0, 0}, 5));
}

// What guitarists do and the fitted weights learned: the A-minor shape is middle on the D string,
// ring on the G, index on the B, held through the arpeggio (not a finger per note on arrival).
TEST(FingerPass, TheFittedWeightsHoldTheAMinorShape) {
  const Written w = a_minor_then_c(2, 0.125);
  HandrixOptions o;
  o.finger_pass.enabled = true;
  const Plan plan = fingered(w, o);
  for (std::size_t b = 0; b < 2; ++b) {
    EXPECT_EQ(plan.notes[b * 5 + 1].finger, 2) << "E3, bar " << b;
    EXPECT_EQ(plan.notes[b * 5 + 2].finger, 3) << "A3, bar " << b;
    EXPECT_EQ(plan.notes[b * 5 + 3].finger, 1) << "C4, bar " << b;
    EXPECT_EQ(plan.notes[b * 5 + 1].hand_position, 1);
  }
  EXPECT_EQ(plan.notes[11].finger, 3) << "C major: C3 with the ring";
  EXPECT_EQ(plan.notes[12].finger, 2) << "... E3 with the middle";
  for (std::size_t i = 0; i < plan.notes.size(); ++i) {
    EXPECT_EQ(plan.notes[i].string, w.plan.notes[i].string) << "strings and frets stay as planned";
    EXPECT_EQ(plan.notes[i].fret, w.plan.notes[i].fret);
    if (plan.notes[i].fret == 0) {
      EXPECT_EQ(plan.notes[i].finger, 0);
    }
  }
}

TEST(FingerPass, ARehearsalsAvoidedFingerIsNotChosenAgain) {
  const Written w = a_minor_then_c(2, 0.125);
  HandrixOptions o;
  o.finger_pass.enabled = true;
  const Plan first = fingered(w, o);
  o.avoid.push_back({1, first.notes[1].string, first.notes[1].fret, first.notes[1].finger});
  const Plan again = fingered(w, o);
  EXPECT_NE(again.notes[1].finger, first.notes[1].finger);
  EXPECT_EQ(again.notes[1].finger, again.notes[6].finger) << "the shape is held with the new finger";
  o.finger_pass.enabled = false;
  const Plan off = fingered(w, o);
  for (std::size_t i = 0; i < off.notes.size(); ++i) EXPECT_EQ(off.notes[i].finger, w.plan.notes[i].finger);
}

// The fit learns what the tabs say: trained on pieces whose fingers hold one rule (here the
// unusual ring-and-little A-minor shape, index on the B string), the pass plays it, also on a
// piece at another tempo it did not see.
TEST(FingerPass, TheFitLearnsTheTabsFingers) {
  std::vector<FitPiece> pieces;
  for (int k = 0; k < 3; ++k) {
    const Written w = a_minor_then_c(3 + k, 0.1 + 0.05 * k);
    FitPiece p;
    p.name = "piece" + std::to_string(k);
    p.lengths = "real";
    p.score = w.score;
    for (std::size_t i = 0; i < w.score.notes.size(); ++i) {
      const NoteFingering& f = w.plan.notes[i];
      int finger = f.fret == 0 ? -1 : 0;
      if (i + 4 < w.score.notes.size()) finger = f.fret == 0 ? -1 : (i % 5 == 1 ? 3 : i % 5 == 2 ? 4 : 1);
      p.truth.push_back(
          {w.score.notes[i].onset_s, w.score.notes[i].pitch, f.string, f.fret, finger <= 0 ? -1 : finger});
    }
    pieces.push_back(std::move(p));
  }
  std::vector<const FitPiece*> train;
  for (const FitPiece& p : pieces) train.push_back(&p);
  HandrixOptions o;
  o.finger_pass.enabled = true;
  FitOptions fo;
  o.finger_pass.weights = fit_finger_pass(train, o, fo);
  const Plan plan = fingered(a_minor_then_c(4, 0.3), o);
  for (std::size_t b = 0; b < 4; ++b) {
    EXPECT_EQ(plan.notes[b * 5 + 1].finger, 3) << "bar " << b;
    EXPECT_EQ(plan.notes[b * 5 + 2].finger, 4) << "bar " << b;
    EXPECT_EQ(plan.notes[b * 5 + 3].finger, 1) << "bar " << b;
  }
}

// A tab's strings and frets fingered by finger_given: the pass's left hand (the A-minor shape as the
// fitted weights hold it), the right hand's alternation, strings and frets kept.
TEST(FingerPass, FingerGivenFingersATabsStringsAndFrets) {
  const Written w = a_minor_then_c(2, 0.125);
  Plan plan = w.plan;
  finger_given(w.score, Fretboard{}, plan);
  EXPECT_EQ(plan.notes[1].finger, 2) << "E3";
  EXPECT_EQ(plan.notes[2].finger, 3) << "A3";
  EXPECT_EQ(plan.notes[3].finger, 1) << "C4";
  for (std::size_t i = 0; i < plan.notes.size(); ++i) {
    EXPECT_EQ(plan.notes[i].string, w.plan.notes[i].string);
    EXPECT_EQ(plan.notes[i].fret, w.plan.notes[i].fret);
    if (plan.notes[i].string >= 4) {
      EXPECT_EQ(plan.notes[i].pluck, PluckFinger::kThumb) << i;
    }
  }
  // The treble strings alternate: no finger plucks two notes in a row.
  EXPECT_NE(plan.notes[2].pluck, plan.notes[3].pluck);
}

// A tab that gives some fingers keeps them, and its other stopped notes are fingered around them:
// A minor held over two bars (one shape), the file giving E3 the ring and A3 the middle in bar 1
// only (the pass alone gives 2 and 3): bar 2's E3 and A3 take those fingers too.
TEST(FingerPass, FingerGivenKeepsTheFingersTheFileGivesAndFingersTheRestAroundThem) {
  Written w = a_minor_then_c(2, 0.125);
  w.score.notes[1].finger = 3;
  w.score.notes[2].finger = 2;
  Plan plan = w.plan;
  finger_given(w.score, Fretboard{}, plan);
  EXPECT_EQ(plan.notes[1].finger, 3) << "E3, given";
  EXPECT_EQ(plan.notes[2].finger, 2) << "A3, given";
  EXPECT_EQ(plan.notes[6].finger, 3) << "E3 in bar 2";
  EXPECT_EQ(plan.notes[7].finger, 2) << "A3 in bar 2";
  EXPECT_EQ(plan.notes[3].finger, 1) << "C4";
  EXPECT_EQ(plan.notes[8].finger, 1) << "C4 in bar 2";
}
