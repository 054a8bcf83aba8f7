#include "gtr/core/guitar.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <sstream>

#include "gtr/core/error.h"
#include "gtr/core/score.h"

namespace gtr {

namespace {

std::string trim(std::string_view s) {
  std::size_t b = 0, e = s.size();
  while (b < e && std::isspace(static_cast<unsigned char>(s[b]))) ++b;
  while (e > b && std::isspace(static_cast<unsigned char>(s[e - 1]))) --e;
  return std::string(s.substr(b, e - b));
}

int letter_semitone(char c) {
  switch (std::toupper(static_cast<unsigned char>(c))) {
    case 'C':
      return 0;
    case 'D':
      return 2;
    case 'E':
      return 4;
    case 'F':
      return 5;
    case 'G':
      return 7;
    case 'A':
      return 9;
    case 'B':
      return 11;
    default:
      return -1;
  }
}

}  // namespace

std::optional<int> parse_note_name(std::string_view text) {
  std::string t = trim(text);
  if (t.empty()) return std::nullopt;
  int semitone = letter_semitone(t[0]);
  if (semitone < 0) return std::nullopt;
  std::size_t i = 1;
  while (i < t.size() && (t[i] == '#' || t[i] == 'b')) semitone += (t[i++] == '#') ? 1 : -1;
  if (i >= t.size()) return std::nullopt;
  bool negative = false;
  if (t[i] == '-') negative = true, ++i;
  if (i >= t.size() || t.size() - i > 2) return std::nullopt;
  int octave = 0;
  for (; i < t.size(); ++i) {
    if (!std::isdigit(static_cast<unsigned char>(t[i]))) return std::nullopt;
    octave = octave * 10 + (t[i] - '0');
  }
  if (negative) octave = -octave;
  int pitch = (octave + 1) * 12 + semitone;
  if (pitch < 0 || pitch > 127) return std::nullopt;
  return pitch;
}

std::string note_name(int pitch) {
  static const char* names[] = {"C", "C#", "D", "D#", "E", "F", "F#", "G", "G#", "A", "A#", "B"};
  int octave = pitch / 12 - 1;
  return std::string(names[((pitch % 12) + 12) % 12]) + std::to_string(octave);
}

Tuning Tuning::parse(std::string_view text, std::string_view what) {
  std::string t = trim(text);
  auto fail = [&](const std::string& why) { return InputError(std::string(what) + ": '" + t + "': " + why); };
  std::vector<int> low_to_high;
  if (t.find(',') != std::string::npos) {
    std::stringstream ss(t);
    std::string item;
    while (std::getline(ss, item, ',')) {
      std::string v = trim(item);
      if (!v.empty() &&
          std::all_of(v.begin(), v.end(), [](char c) { return std::isdigit(static_cast<unsigned char>(c)); })) {
        if (v.size() > 3) throw fail("'" + v + "' is not a MIDI number");
        int p = std::stoi(v);
        if (p > 127) throw fail("'" + v + "' is not a MIDI number");
        low_to_high.push_back(p);
      } else if (auto p = parse_note_name(v)) {
        low_to_high.push_back(*p);
      } else {
        throw fail("'" + v + "' is neither a note name (E2) nor a MIDI number (40)");
      }
    }
  } else {
    // Letters only, low to high ("DADGBE", "EADGBE", "DGDGBD"); octaves follow standard tuning.
    std::vector<int> semis;
    for (std::size_t i = 0; i < t.size(); ++i) {
      int s = letter_semitone(t[i]);
      if (s < 0) throw fail("expected six note letters such as DADGBE or a list such as E2,A2,D3,G3,B3,E4");
      if (i + 1 < t.size() && (t[i + 1] == '#' || t[i + 1] == 'b')) s += (t[++i] == '#') ? 1 : -1;
      semis.push_back(s);
    }
    if (semis.size() != kStrings) throw fail("expected six strings");
    const std::array<int, kStrings> standard_low_to_high{40, 45, 50, 55, 59, 64};
    for (std::size_t i = 0; i < kStrings; ++i) {
      // The pitch class nearest to the standard string, so "D" on string 6 is D2 (drop D).
      int best = 0, best_dist = 1000;
      for (int cand = standard_low_to_high[i] - 6; cand <= standard_low_to_high[i] + 6; ++cand) {
        if (((cand % 12) + 12) % 12 != ((semis[i] % 12) + 12) % 12) continue;
        int d = std::abs(cand - standard_low_to_high[i]);
        if (d < best_dist || (d == best_dist && cand < best)) best = cand, best_dist = d;
      }
      low_to_high.push_back(best);
    }
  }
  if (low_to_high.size() != kStrings) throw fail("expected six strings, got " + std::to_string(low_to_high.size()));
  Tuning tuning;
  for (std::size_t i = 0; i < kStrings; ++i) tuning.open_pitch[kStrings - 1 - i] = low_to_high[i];
  return tuning;
}

std::string Tuning::to_string() const {
  std::string out;
  for (int s = kStrings; s >= 1; --s) {
    if (!out.empty()) out += ',';
    out += note_name(open(s));
  }
  return out;
}

Fretboard::Fretboard(GuitarSpec spec) : spec_(spec) {
  if (spec_.frets < 1 || spec_.frets > 36)
    throw InputError("GuitarSpec::frets: " + std::to_string(spec_.frets) + " is not between 1 and 36");
  if (spec_.capo < 0 || spec_.capo >= spec_.frets)
    throw InputError("GuitarSpec::capo: " + std::to_string(spec_.capo) + " must be below the highest fret");
  if (!(spec_.scale_length_mm > 100.0 && spec_.scale_length_mm < 2000.0)) throw InputError("scale length out of range");
}

double Fretboard::fret_y_mm(int absolute_fret) const {
  return spec_.scale_length_mm * (1.0 - std::pow(2.0, -absolute_fret / 12.0));
}

double Fretboard::string_x_mm(int string, double y_mm) const {
  // String 1 at +span/2, string 6 at -span/2; the span widens linearly from nut to saddle.
  double t = std::clamp(y_mm / spec_.scale_length_mm, 0.0, 1.0);
  double span = spec_.nut_string_span_mm + t * (spec_.bridge_string_span_mm - spec_.nut_string_span_mm);
  return span * (0.5 - (string - 1) / 5.0);
}

Vec2mm Fretboard::press_point(int string, int fret) const {
  int absolute = fret + spec_.capo;
  double y;
  if (fret <= 0) {
    y = fret_y_mm(spec_.capo);
  } else {
    // A quarter of the fret's width behind the wire: where players press to avoid buzz.
    double wire = fret_y_mm(absolute), previous = fret_y_mm(absolute - 1);
    y = wire - 0.25 * (wire - previous);
  }
  return {string_x_mm(string, y), y};
}

std::vector<StringFret> Fretboard::candidates(int pitch_) const {
  std::vector<StringFret> out;
  for (int s = 1; s <= kStrings; ++s) {
    int fret = pitch_ - open_pitch(s);
    if (fret >= 0 && fret <= max_fret()) out.push_back({s, fret});
  }
  return out;
}

int Fretboard::lowest_pitch() const {
  int lo = 127;
  for (int s = 1; s <= kStrings; ++s) lo = std::min(lo, open_pitch(s));
  return lo;
}

int Fretboard::highest_pitch() const {
  int hi = 0;
  for (int s = 1; s <= kStrings; ++s) hi = std::max(hi, pitch(s, max_fret()));
  return hi;
}

void fit_to_range(Score& score, const Fretboard& board, OutOfRange policy, const std::string& source) {
  const int lo = board.lowest_pitch(), hi = board.highest_pitch();
  std::vector<Note> kept;
  kept.reserve(score.notes.size());
  for (Note n : score.notes) {
    if (n.pitch >= lo && n.pitch <= hi) {
      kept.push_back(n);
      continue;
    }
    char when[32];
    std::snprintf(when, sizeof when, "%.3f", n.onset_s);
    std::string what = note_name(n.pitch) + " (MIDI " + std::to_string(n.pitch) + ") at " + when + " s";
    if (policy == OutOfRange::kError)
      throw InputError(source + ": " + what + " is outside the guitar's range " + note_name(lo) + ".." + note_name(hi));
    if (policy == OutOfRange::kSkip) {
      score.warnings.push_back(what + " is out of range: skipped");
      continue;
    }
    int p = n.pitch;
    while (p < lo) p += 12;
    while (p > hi) p -= 12;
    if (p < lo) {  // range narrower than an octave: cannot happen with six strings, but stay safe
      score.warnings.push_back(what + " is out of range: skipped");
      continue;
    }
    score.warnings.push_back(what + " is out of range: moved to " + note_name(p));
    n.pitch = p;
    n.string = n.fret = n.finger = -1;
    kept.push_back(n);
  }
  score.notes = std::move(kept);
}

}  // namespace gtr
