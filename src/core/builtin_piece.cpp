#include "gtr/core/builtin_piece.h"

#include <array>

namespace gtr {

namespace {

// One bar of 3/4 in triplet eighths: on every beat the melody (string 1) then the two inner
// strings (2 and 3), with the bass (a MIDI pitch) on beat one. Pitches as MIDI numbers.
struct Bar {
  int bass;
  int inner2;  // string 2 note of the arpeggio
  int inner3;  // string 3 note of the arpeggio
  std::array<int, 3> melody;
};

// E2=40 A2=45 B2=47; B3=59 C4=60 G3=55 A3=57; melody B4=71 A4=69 G4=67 F#4=66 E4=64
// E5=76 D5=74 C5=72 D#5=75.
constexpr std::array<Bar, 16> kBars{{
    {40, 59, 55, {71, 71, 71}},  // Em
    {40, 59, 55, {71, 69, 67}},
    {40, 59, 55, {67, 66, 64}},
    {40, 59, 55, {64, 67, 71}},
    {40, 59, 55, {76, 76, 76}},
    {40, 59, 55, {76, 74, 72}},
    {45, 60, 57, {72, 71, 69}},  // Am
    {45, 60, 57, {69, 71, 72}},
    {47, 59, 57, {71, 72, 71}},  // B7
    {47, 59, 57, {75, 72, 71}},
    {40, 59, 55, {71, 69, 67}},  // Em
    {40, 59, 55, {67, 66, 64}},
    {47, 59, 57, {66, 66, 66}},  // B7
    {47, 59, 57, {66, 67, 66}},
    {40, 59, 55, {64, 64, 64}},  // Em
    {40, 59, 55, {64, 64, 64}},
}};

}  // namespace

Score builtin_romance() {
  Score score;
  score.title = "Romance (anonymous), bars 1-16";
  constexpr double kBpm = 84.0;
  constexpr double kBeat = 60.0 / kBpm;
  constexpr double kStep = kBeat / 3.0;
  score.tempo.push_back({0.0, kBpm});
  double t = 0.0;
  for (std::size_t b = 0; b < kBars.size(); ++b) {
    const Bar& bar = kBars[b];
    const bool last = b + 1 == kBars.size();
    score.notes.push_back({t, 3 * kBeat, bar.bass, 72, 0, 0});
    for (int beat = 0; beat < 3; ++beat) {
      const double onset = t + beat * kBeat;
      const double melody_len = last && beat == 2 ? 2 * kBeat : kBeat;
      score.notes.push_back({onset, melody_len, bar.melody[static_cast<std::size_t>(beat)], 88, 0, 0});
      score.notes.push_back({onset + kStep, kBeat - kStep, bar.inner2, 60, 0, 0});
      score.notes.push_back({onset + 2 * kStep, kBeat - 2 * kStep, bar.inner3, 56, 0, 0});
    }
    t += 3 * kBeat;
  }
  sort_notes(score);
  update_length(score);
  return score;
}

}  // namespace gtr
