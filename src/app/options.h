// Options shared by the commands, and the steps every command starts with: read the input into a
// Score, build the guitar, choose the fingering. Main thread only.
#pragma once

#include <CLI/CLI.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "gtr/core/guitar.h"
#include "gtr/core/score.h"
#include "gtr/fingering/handrix.h"
#include "gtr/fingering/plan.h"
#include "gtr/midi/smf_reader.h"

namespace gtr::app {

// The option strings of the commands, typed here once (the stages below take the enums): each
// throws InputError naming the flag for a name it does not know.
fingering::Method parse_method(std::string_view text);  // --fingering, --methods
OutOfRange parse_out_of_range(std::string_view text);   // --out-of-range

// An option taking one of `names` (in the order the help lists them), stored typed in `field`: the
// CLI checks the name (and names the flag when it is none of them), then parses it.
template <class E, class Parse>
CLI::Option* add_choice(CLI::App& cmd, const std::string& flag, E& field, std::vector<std::string> names, Parse parse,
                        const std::string& help) {
  return cmd
      .add_option_function<std::string>(
          flag, [&field, parse](const std::string& s) { field = parse(s); }, help)
      ->check(CLI::IsMember(std::move(names)));
}

struct InputOptions {
  std::string file;  // empty = the built-in piece
  std::optional<int> track;
  std::optional<int> channel;
  std::vector<std::string> parts;  // --part N|NAME (MIDI): empty = the guitar parts if any, else all
  bool drums = false;
  double tempo = 1.0;     // tempo factor: 2 = twice as fast
  std::string durations;  // --durations FILE: one length per note event of a tab, in beats
};

struct GuitarOptions {
  std::string tuning = "E2,A2,D3,G3,B3,E4";
  int frets = 20;
  int capo = 0;
  std::string preset = "classical";
  OutOfRange out_of_range = OutOfRange::kTranspose;
};

struct FingeringOptions {
  fingering::Method method = fingering::Method::kWindow;  // window | global | live | lowest
  std::string skill = "intermediate";                     // novice | intermediate | expert
  std::optional<double> hand_size_mm;                     // overrides the skill preset's hand length
  std::optional<int> lookahead;                           // W, overrides the skill preset's
  bool refinger = false;                                  // --refinger: optimise even where the file gives string/fret
  // --finger-pass / --no-finger-pass: the left hand's fingers a held shape at a time (the library's default)
  bool finger_pass = fingering::FingerPassOptions{}.enabled;
};
// The optimiser's settings from the options (skill preset, then --hand-size and --lookahead).
fingering::HandrixOptions make_handrix_options(const FingeringOptions& f);

void add_input_options(CLI::App& cmd, InputOptions& o);
void add_guitar_options(CLI::App& cmd, GuitarOptions& o);
void add_fingering_options(CLI::App& cmd, FingeringOptions& o);

// Reads the file (by its extension) or the built-in piece; fits it to the guitar's range.
// Warnings go to stderr, one line each. Throws InputError.
Score load_score(const InputOptions& in, const Fretboard& board, OutOfRange policy);
Fretboard make_fretboard(const GuitarOptions& g);
// A MIDI file by its extension (.mid, .midi, .kar, .smf, any case).
bool is_midi_file(const std::string& path);
// The MIDI reader's options from the input options: --track, --channel, --drums, --part, and the
// guitar parts by default.
midi::ReadOptions midi_read_options(const InputOptions& in);
// A part's GM program name, or "drums" on channel 10.
std::string program_name(const Part& part);
// "2 'Lead' (Electric Guitar (clean), track 1, channel 3)": a part as the messages name it (1-based index).
std::string describe_part(std::size_t index, const Part& part);
// The one line saying which parts of a MIDI file play (nothing for files without parts).
std::string part_selection_line(const Score& score);
fingering::Plan make_plan(const Score& score, const Fretboard& board, const FingeringOptions& f);
// The fingering the file itself states (a tab, MusicXML with <technical>), when every note has a
// string and fret that sound its pitch on this guitar; missing left fingers follow the hand
// position (lowest fret of the event = index finger), plucking: thumb on strings 4-6, i/m
// alternating above. Otherwise nullopt, with the reason in `why` when given.
std::optional<fingering::Plan> plan_from_score(const Score& score, const Fretboard& board, std::string* why = nullptr);
// Copies string, fret and finger of the plan into the score's notes.
void apply_plan(Score& score, const fingering::Plan& plan);

// Prints each warning on stderr as "guitarist: warning: <source>: <text>", at most `limit`, then a count.
void print_warnings(const std::string& source, const std::vector<std::string>& warnings, std::size_t limit = 20);

}  // namespace gtr::app
