// The left hand's fingers chosen after the strings and frets: the notes a hand holds together
// (consecutive events whose stopped notes fit one hand shape, within held_shape_s) are fingered
// as one chord shape, as a guitarist holds the shape of an arpeggio, and the shapes are chained by
// a beam search under learned weights (fitted to the fingered human tabs, `guitarist eval
// --fit`) and the hands' own time limits. It changes only NoteFingering::finger, hand_position
// and barre of stopped notes; strings and frets stay as planned.
#pragma once

#include <array>

#include "gtr/fingering/fitted_model.h"

namespace gtr::fingering {

// The features the weights price, in order (a fitted array in fitted_model.h follows it).
namespace finger_pass {
inline constexpr int kFingerBand = 0;     // finger i on a fret of band b (1-4, 5-8, 9-12, 13+): [(i-1)*4 + b]
inline constexpr int kFingerString = 16;  // finger i on string s: [(i-1)*6 + s-1]
inline constexpr int kFingerOffset = 40;  // finger i this many frets off its rest in the shape (-2..2): [(i-1)*5 + d+2]
inline constexpr int kBarre = 60;         // the index across two or more notes of the shape's lowest fret
inline constexpr int kPairStretch = 61;   // two fingers' fret distance minus their finger distance (-3..2): [d+3]
inline constexpr int kSameFretOrder =
    67;  // two fingers on one fret: the lower finger on the higher string (0) or lower (1)
inline constexpr int kPositionBand = 69;  // the shape's index position by band: [b]
inline constexpr int kShift = 73;         // the position moved this many frets from the last shape (0..5+): [n]
inline constexpr int kQuickShift = 79;    // ... within 0.2 s of it
inline constexpr int kKeep = 80;          // a finger pressing the spot it held in the last shape
inline constexpr int kSlide = 81;         // ... a spot on the same string
inline constexpr int kAcross = 82;        // ... a spot on the same fret
inline constexpr int kMove = 83;          // ... elsewhere
inline constexpr int kSwap = 84;          // a spot the last shape held with another finger
inline constexpr int kWeights = 85;
}  // namespace finger_pass

struct FingerPassOptions {
  // On by default: its fingers agree with the players' more (cross-validated 59.98 / 62.31 / 62.45 %
  // on real / gap / legato lengths against 55.9 / 56.5 / 56.7), and the hands play its shapes as
  // cleanly as the main search's (ik::Motion lifts held fingers off the palm's moves and keeps idle
  // fingers above the strings).
  bool enabled = true;
  // Whether a rehearsal's re-plans of the passages the hands missed keep the pass; false: they fall
  // back to the main search's fingers there, which the hands were tuned on (ClassTab MIDI sweep
  // 98.78 % hit against 98.55 % keeping the pass, 98.79 % without it).
  bool in_rehearsal = false;
  int beam = 8;               // shapes' fingerings kept per step
  double held_shape_s = 1.5;  // a shape lasts at most this long from its first onset
  std::array<double, finger_pass::kWeights> weights = fitted::finger_pass;
};

}  // namespace gtr::fingering
