// The plucking hand (classical convention): the thumb p takes the bass strings 4-6; i, m, a the
// treble strings 3, 2, 1 (their home strings in an arpeggio), alternating so that no finger
// plucks two quick notes in a row where another can (RightHand::kAlternateWithinS); a chord gets
// one finger per string, p on its bass.
#include "right_hand.h"

#include <algorithm>

#include "gtr/fingering/handrix.h"

namespace gtr::fingering {

namespace detail {

namespace {

PluckFinger home_finger(int string) {
  return string == 1 ? PluckFinger::kRing : string == 2 ? PluckFinger::kMiddle : PluckFinger::kIndex;
}

}  // namespace

PluckFinger RightHand::single(int string, std::optional<double> onset_s) {
  if (string >= 4) return PluckFinger::kThumb;
  PluckFinger f = home_finger(string);
  const bool soon = !onset_s || *onset_s - last_s_ < kAlternateWithinS;
  if (onset_s) last_s_ = *onset_s;
  if (f == last_ && soon) {
    // Alternate: i <-> m, and a gives way to m (the a-m pair on the first string).
    f = last_ == PluckFinger::kIndex    ? PluckFinger::kMiddle
        : last_ == PluckFinger::kMiddle ? PluckFinger::kIndex
                                        : PluckFinger::kMiddle;
  }
  last_ = f;
  return f;
}

void RightHand::chord(const int* strings, int n, PluckFinger* out, std::optional<double> onset_s) {
  if (n == 1) {
    out[0] = single(strings[0], onset_s);
    return;
  }
  if (onset_s) last_s_ = *onset_s;
  // Order the notes from the lowest string (6) up.
  std::array<int, 16> order{};
  const int m = std::min(n, 16);
  for (int k = 0; k < m; ++k) order[static_cast<std::size_t>(k)] = k;
  std::sort(order.begin(), order.begin() + m, [&](int a, int b) { return strings[a] > strings[b]; });
  for (int k = m; k < n; ++k) out[k] = PluckFinger::kThumb;
  const PluckFinger treble[3] = {PluckFinger::kIndex, PluckFinger::kMiddle, PluckFinger::kRing};
  int first_treble = 0;
  // The thumb takes the bass note, and every further bass note that i m a cannot cover.
  if (strings[order[0]] >= 4 || m > 3) {
    out[order[0]] = PluckFinger::kThumb;
    first_treble = 1;
    while (m - first_treble > 3) out[order[static_cast<std::size_t>(first_treble++)]] = PluckFinger::kThumb;
  }
  const int rest = m - first_treble;
  // With fewer than three treble notes, the top note keeps the finger of its home string's
  // side of the hand: (m, a) for two upper notes on strings 2 and 1, else (i, m).
  int offset = 0;
  if (rest == 2 && strings[order[static_cast<std::size_t>(first_treble)]] <= 2) offset = 1;
  if (rest == 1) offset = std::max(0, 3 - strings[order[static_cast<std::size_t>(first_treble)]]);
  for (int k = 0; k < rest; ++k)
    out[order[static_cast<std::size_t>(first_treble + k)]] = treble[std::min(2, k + offset)];
  last_ = rest > 0 ? out[order[static_cast<std::size_t>(m - 1)]] : PluckFinger::kThumb;
}

void assign_right_hand(const Score& score, Plan& plan, const std::vector<std::vector<std::size_t>>& events) {
  RightHand rh;
  std::array<int, 16> strings{};
  std::array<PluckFinger, 16> fingers{};
  for (const auto& ev : events) {
    const int n = static_cast<int>(std::min<std::size_t>(ev.size(), strings.size()));
    for (int k = 0; k < n; ++k)
      strings[static_cast<std::size_t>(k)] = plan.notes[ev[static_cast<std::size_t>(k)]].string;
    rh.chord(strings.data(), n, fingers.data(), score.notes[ev.front()].onset_s);
    for (std::size_t k = 0; k < ev.size(); ++k)
      plan.notes[ev[k]].pluck = k < strings.size() ? fingers[k] : PluckFinger::kThumb;
  }
}

}  // namespace detail

void assign_right_hand(const Score& score, Plan& plan, double chord_tolerance_s) {
  detail::assign_right_hand(score, plan, group_events(score, chord_tolerance_s));
}

}  // namespace gtr::fingering
