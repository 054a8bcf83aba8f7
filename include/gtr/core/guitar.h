// The guitar: tuning, fret geometry, string spacing and the (string, fret) candidates of a pitch.
//
// Fretboard frame (millimetres): x across the strings, from string 6 (x < 0) to string 1 (x > 0),
// 0 on the neck's centre line; y along the neck from the nut (y = 0) toward the body; z the
// fretboard normal, out of the wood. Strings are numbered 1 (highest) to 6 (lowest); fret 0 is the
// open string. With a capo, frets count from the capo (as tabs write them).
#pragma once

#include <array>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace gtr {

inline constexpr int kStrings = 6;

// Open-string pitches, index 0 = string 1 (high E).
struct Tuning {
  std::array<int, kStrings> open_pitch{64, 59, 55, 50, 45, 40};

  static Tuning standard() { return {}; }
  // "E2,A2,D3,G3,B3,E4" or "40,45,50,55,59,64" (low to high, as guitarists say them),
  // or "DADGBE"-style letters low to high. Throws InputError naming `what` on bad text.
  static Tuning parse(std::string_view text, std::string_view what = "tuning");
  int open(int string) const { return open_pitch[static_cast<std::size_t>(string - 1)]; }
  std::string to_string() const;  // "E2,A2,D3,G3,B3,E4"
};

// "C4" -> 60, "F#2" -> 42, "Bb3" -> 58. Returns nullopt if it is not a note name.
std::optional<int> parse_note_name(std::string_view text);
std::string note_name(int pitch);  // 60 -> "C4"

struct GuitarSpec {
  double scale_length_mm = 650.0;       // classical; 647.7 for the electric preset
  double nut_string_span_mm = 43.0;     // string 6 to string 1 at the nut
  double bridge_string_span_mm = 58.0;  // string 6 to string 1 at the saddle
  int frets = 20;                       // highest playable fret (positions 0..frets)
  int capo = 0;                         // fret of the capo, 0 = none
  Tuning tuning;

  static GuitarSpec classical() { return {}; }
  static GuitarSpec electric() {
    GuitarSpec g;
    g.scale_length_mm = 647.7;
    g.nut_string_span_mm = 35.0;
    g.bridge_string_span_mm = 52.0;
    g.frets = 22;
    return g;
  }
};

struct StringFret {
  int string = 1;  // 1..6
  int fret = 0;    // 0..frets-capo, counted from the capo
  friend bool operator==(const StringFret&, const StringFret&) = default;
};

struct Vec2mm {
  double x = 0, y = 0;
};

class Fretboard {
 public:
  explicit Fretboard(GuitarSpec spec = {});

  const GuitarSpec& spec() const { return spec_; }
  // Highest fret a note may use, counted from the capo.
  int max_fret() const { return spec_.frets - spec_.capo; }
  // Sounding pitch of string s (1..6) stopped at fret f (counted from the capo).
  int pitch(int string, int fret) const { return spec_.tuning.open(string) + spec_.capo + fret; }
  int open_pitch(int string) const { return pitch(string, 0); }

  // Distance from the nut to fret wire n (absolute fret number): d_n = L (1 - 2^(-n/12)).
  double fret_y_mm(int absolute_fret) const;
  // x of string s at distance y from the nut (strings fan out toward the bridge).
  double string_x_mm(int string, double y_mm) const;
  // Where a fingertip stops string s at fret f (counted from the capo): just behind the fret
  // wire, on the string. For fret 0, the nut (or the capo).
  Vec2mm press_point(int string, int fret) const;

  // Every (string, fret) that sounds `pitch`, from string 1 to 6.
  std::vector<StringFret> candidates(int pitch) const;
  int lowest_pitch() const;
  int highest_pitch() const;

 private:
  GuitarSpec spec_;
};

// What to do with notes no string can play.
enum class OutOfRange { kTranspose, kSkip, kError };

struct Score;
// Applies the policy to every note of the score; appends a warning naming each note it changed or
// dropped (pitch and onset). kError throws InputError naming `source` and the first such note.
void fit_to_range(Score& score, const Fretboard& board, OutOfRange policy, const std::string& source);

}  // namespace gtr
