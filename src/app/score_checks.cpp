#include "score_checks.h"

#include <algorithm>
#include <cstdio>
#include <string>
#include <vector>

#include "gtr/core/guitar.h"

namespace gtr::app {

namespace {

std::string at(const Note& n) {
  char buf[48];
  std::snprintf(buf, sizeof buf, " at %.3f s", n.onset_s);
  return note_name(n.pitch) + buf;
}

std::string seconds(double s) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f s", s);
  return buf;
}

// The fewest stopped notes that put every pitch of `chord` (at most six) on its own string with the
// hand at `position` (stopped frets position..position+3, open strings free); kStrings + 1 if none.
int stopped_needed(const std::vector<int>& chord, const Fretboard& board, int position) {
  const std::size_t n = chord.size();
  const unsigned full = (1u << n) - 1;
  constexpr int kNone = kStrings + 1;
  std::vector<int> best(full + 1, kNone), next;
  best[0] = 0;
  const int top_fret = std::min(position + 3, board.max_fret());
  for (int s = 1; s <= kStrings; ++s) {
    next = best;  // this string left silent
    for (unsigned mask = 0; mask <= full; ++mask) {
      if (best[mask] == kNone) continue;
      for (std::size_t i = 0; i < n; ++i) {
        if (mask & (1u << i)) continue;
        const int fret = chord[i] - board.open_pitch(s);
        const int cost = fret == 0 ? 0 : fret >= position && fret <= top_fret ? 1 : kNone;
        if (cost == kNone) continue;
        int& to = next[mask | (1u << i)];
        to = std::min(to, best[mask] + cost);
      }
    }
    best.swap(next);
  }
  return best[full];
}

// Which of `pitches` (distinct, high to low, more than six) one hand can hold at once: the highest
// (the melody) first, then the lowest (the bass), then the others from the top down, each kept when
// some hand position still holds everything kept so far: one string each, open or stopped within
// four frets, at most four stopped (a finger each). Empty when not even the highest can be placed.
std::vector<int> holdable_subset(const std::vector<int>& pitches, const Fretboard& board, std::size_t at_most) {
  std::vector<int> order{pitches.front(), pitches.back()};
  order.insert(order.end(), pitches.begin() + 1, pitches.end() - 1);
  std::vector<int> positions;
  for (int p = 1; p <= std::max(1, board.max_fret()); ++p) positions.push_back(p);
  std::vector<int> kept;
  for (int pitch : order) {
    if (kept.size() == at_most) break;
    kept.push_back(pitch);
    std::vector<int> still;
    for (int p : positions)
      if (stopped_needed(kept, board, p) <= 4) still.push_back(p);
    if (still.empty())
      kept.pop_back();
    else
      positions.swap(still);
  }
  return kept;
}

}  // namespace

void make_playable(Score& score, const Fretboard& board, const ScoreLimits& limits) {
  auto& notes = score.notes;
  std::vector<std::string>& warn = score.warnings;

  if (score.tempo.size() > 1) {
    const double span = std::max(score.tempo.back().time_s - score.tempo.front().time_s, 1e-3);
    if (static_cast<double>(score.tempo.size()) / span > limits.tempo_changes_per_s)
      warn.push_back(std::to_string(score.tempo.size()) + " tempo changes in " + seconds(span) + " (more than " +
                     std::to_string(static_cast<int>(limits.tempo_changes_per_s)) +
                     " a second): every one is applied to the note times; MusicXML export shows the first");
  }

  // Chords: same pitch twice at once is one sound; more than six notes, the six a player keeps.
  std::vector<Note> kept;
  kept.reserve(notes.size());
  std::size_t unisons = 0, dropped = 0;
  std::string first_unison, first_crowd;
  for (std::size_t i = 0; i < notes.size();) {
    std::size_t j = i + 1;
    while (j < notes.size() && notes[j].onset_s - notes[i].onset_s < limits.simultaneous_s) ++j;
    std::vector<Note> chord(notes.begin() + static_cast<std::ptrdiff_t>(i),
                            notes.begin() + static_cast<std::ptrdiff_t>(j));
    std::stable_sort(chord.begin(), chord.end(), [](const Note& a, const Note& b) { return a.pitch > b.pitch; });
    std::vector<Note> distinct;
    for (const Note& n : chord) {
      // A tab's unison on two named strings is deliberate (campanella): kept.
      const bool two_strings =
          !distinct.empty() && distinct.back().string >= 1 && n.string >= 1 && distinct.back().string != n.string;
      if (!distinct.empty() && distinct.back().pitch == n.pitch && !two_strings) {
        Note& d = distinct.back();  // one string: the longest and loudest of the copies
        d.duration_s = std::max(d.duration_s, n.duration_s);
        d.velocity = std::max(d.velocity, n.velocity);
        if (unisons++ == 0) first_unison = at(n);
        continue;
      }
      distinct.push_back(n);
    }
    const std::size_t limit = static_cast<std::size_t>(limits.max_notes_at_once);
    if (distinct.size() > limit) {
      // The melody (the highest notes) and the bass (the lowest) carry the piece.
      if (dropped == 0) {
        char buf[64];
        std::snprintf(buf, sizeof buf, "%zu different notes at once at %.3f s", distinct.size(),
                      distinct.front().onset_s);
        first_crowd = buf;
      }
      std::vector<int> pitches;
      for (const Note& n : distinct) pitches.push_back(n.pitch);
      std::vector<int> keep = holdable_subset(pitches, board, limit);
      if (keep.empty()) keep = {pitches.front(), pitches.back()};
      std::vector<Note> held;
      for (const Note& n : distinct)
        if (std::find(keep.begin(), keep.end(), n.pitch) != keep.end()) held.push_back(n);
      dropped += distinct.size() - held.size();
      distinct.swap(held);
    }
    kept.insert(kept.end(), distinct.begin(), distinct.end());
    i = j;
  }
  if (unisons)
    warn.push_back(std::to_string(unisons) + " notes doubled the same pitch at the same time (first " + first_unison +
                   "): each such unison is played once");
  if (dropped)
    warn.push_back(
        first_crowd + " and " + std::to_string(dropped) +
        " notes left out in all: a guitar has six strings; each such chord keeps its highest and lowest notes "
        "and, from the top down, what one hand holds with them (a string each, within four frets)");
  notes = std::move(kept);
  sort_notes(score);

  std::size_t short_notes = 0, long_notes = 0;
  std::string first_short, first_long;
  double longest = 0.0;
  for (Note& n : notes) {
    if (n.duration_s <= 0.0) {
      if (short_notes++ == 0) first_short = at(n);
      n.duration_s = limits.min_duration_s;
    } else if (n.duration_s > limits.max_duration_s) {
      if (long_notes++ == 0) first_long = at(n);
      longest = std::max(longest, n.duration_s);
      n.duration_s = limits.max_duration_s;
    }
  }
  if (short_notes)
    warn.push_back(std::to_string(short_notes) + " notes of zero length (first " + first_short +
                   "): each is played as a " + std::to_string(static_cast<int>(limits.min_duration_s * 1000 + 0.5)) +
                   " ms pluck");
  if (long_notes) {
    warn.push_back(std::to_string(long_notes) + " notes held longer than " + seconds(limits.max_duration_s) +
                   " (first " + first_long + ", the longest " + seconds(longest) +
                   "): a plucked string is silent long before; each is cut to " + seconds(limits.max_duration_s));
  }
  // The piece ends with its last sound, not with a note that was cut (or a track running on past it).
  double end = 0.0;
  for (const Note& n : notes) end = std::max(end, n.onset_s + n.duration_s);
  if (long_notes && score.length_s > end) score.length_s = end;
  update_length(score);
}

}  // namespace gtr::app
