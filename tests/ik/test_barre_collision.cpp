// Barre and collisions, measured on the posed hand: a barre's flat index presses every string it
// covers, and fingertips on neighbouring strings at one fret are moved apart, each inside its fret.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "gtr/ik/motion.h"

namespace gtr::ik {
namespace {

struct Held {
  int string, fret, finger;
  bool barre;
};

// One chord held for a second after a second of silence, plucked p i m a (the thumb on 4..6).
void chord(const std::vector<Held>& notes, Score& score, fingering::Plan& plan) {
  const Fretboard board;
  const int treble[] = {0, 1, 2, 3};
  int k = 0;
  for (const Held& h : notes) {
    Note n;
    n.onset_s = 1.0;
    n.duration_s = 1.0;
    n.pitch = board.pitch(h.string, h.fret);
    score.notes.push_back(n);
    fingering::NoteFingering f;
    f.string = h.string;
    f.fret = h.fret;
    f.finger = h.finger;
    f.hand_position = 1;
    f.barre = h.barre;
    f.pluck = h.string >= 4 ? fingering::PluckFinger::kThumb
                            : (treble[k++ % 4] == 1       ? fingering::PluckFinger::kIndex
                               : treble[(k - 1) % 4] == 2 ? fingering::PluckFinger::kMiddle
                                                          : fingering::PluckFinger::kRing);
    plan.notes.push_back(f);
  }
  score.length_s = 2.0;
}

// The barre's index lies straight along the fret (its base where the line through its tip wants it,
// the palm turned to let the middle and ring reach too). The little finger's G on string 4 is beyond
// this hand with the index flat (its knuckle ~50 mm past string 1): not asserted.
TEST(Barre, TheFlatIndexPressesEveryStringItCovers) {
  // F major, first-fret barre: index across 1, 2 and 6; ring 5 and little 4 at fret 3; middle 3 at 2.
  Score score;
  fingering::Plan plan;
  chord({{6, 1, 1, true}, {5, 3, 3, false}, {4, 3, 4, false}, {3, 2, 2, false}, {2, 1, 1, true}, {1, 1, 1, true}},
        score, plan);
  const Fretboard board;
  const Motion m(score, plan, board);
  const Contact c = m.contact(1.0);
  for (int s : {1, 2, 6}) {
    const StringContact& sc = c.strings[static_cast<std::size_t>(s - 1)];
    EXPECT_EQ(sc.state, PressState::kPressing) << "string " << s;
    EXPECT_EQ(sc.fret, 1) << "string " << s;
    EXPECT_EQ(sc.finger, 1) << "string " << s;
  }
  EXPECT_EQ(c.strings[2].fret, 2);
  EXPECT_EQ(c.strings[2].state, PressState::kPressing);
  // Before the chord nothing presses.
  for (const StringContact& sc : m.contact(0.2).strings) EXPECT_NE(sc.state, PressState::kPressing);
}

// The index on string 4 gives way toward the nut, the middle too; the palm turns so that all three reach.
TEST(Collision, NeighbouringFingertipsAtOneFretMoveApartInsideTheirFret) {
  // A major shape: index, middle, ring on strings 4, 3, 2, all at fret 2.
  Score score;
  fingering::Plan plan;
  chord({{4, 2, 1, false}, {3, 2, 2, false}, {2, 2, 3, false}}, score, plan);
  const Fretboard board;
  const Motion m(score, plan, board);
  const double r = m.options().fingertip_radius_mm;
  const auto& targets = m.fret_targets();
  ASSERT_EQ(targets.size(), 3u);
  for (std::size_t a = 0; a < targets.size(); ++a) {
    const FretboardPoint pa = m.press_point(a);
    // Inside its own fret space.
    EXPECT_GT(pa.mm.y, m.scene().fret_y_mm(1.0));
    EXPECT_LT(pa.mm.y, m.scene().fret_y_mm(2.0));
    for (std::size_t b = a + 1; b < targets.size(); ++b) {
      if (std::abs(targets[a].string - targets[b].string) != 1) continue;
      const FretboardPoint pb = m.press_point(b);
      // 0.05 mm: the strings fan out along the neck, so moving a pad along its string changes dx a little.
      EXPECT_GE(std::hypot(pa.mm.x - pb.mm.x, pa.mm.y - pb.mm.y), 2 * r - 0.05)
          << targets[a].string << "/" << targets[b].string;
    }
  }
  // The pads as posed at the onset: each of the three strings pressed at fret 2 by its own finger.
  const Contact c = m.contact(1.0);
  for (const auto& t : targets) {
    const StringContact& sc = c.strings[static_cast<std::size_t>(t.string - 1)];
    EXPECT_EQ(sc.state, PressState::kPressing) << "string " << t.string;
    EXPECT_EQ(sc.fret, 2) << "string " << t.string;
    EXPECT_EQ(sc.finger, t.finger) << "string " << t.string;
  }
}

}  // namespace
}  // namespace gtr::ik
