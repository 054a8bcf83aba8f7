#include "options.h"

#include <algorithm>
#include <filesystem>
#include <iostream>

#include "gtr/core/builtin_piece.h"
#include "gtr/core/error.h"
#include "gtr/fingering/evaluate.h"
#include "gtr/fingering/lowest_fret.h"
#include "gtr/fingering/planner.h"
#include "gtr/midi/smf_reader.h"
#include "gtr/tabs/musicxml.h"
#include "gtr/tabs/tab_reader.h"
#include "score_checks.h"

namespace gtr::app {

namespace {

std::string lower_extension(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext;
}

}  // namespace

fingering::Method parse_method(std::string_view text) {
  for (const fingering::Method m : fingering::kPlanners)
    if (text == fingering::to_string(m)) return m;
  throw InputError("--fingering: '" + std::string(text) + "' is not one of window, global, live, lowest");
}

OutOfRange parse_out_of_range(std::string_view text) {
  if (text == "transpose") return OutOfRange::kTranspose;
  if (text == "skip") return OutOfRange::kSkip;
  if (text == "error") return OutOfRange::kError;
  throw InputError("--out-of-range: '" + std::string(text) + "' is not one of skip, transpose, error");
}

void add_input_options(CLI::App& cmd, InputOptions& o) {
  cmd.add_option(
      "file", o.file,
      "MIDI file (.mid), ASCII tab (.txt, .tab) or MusicXML (.musicxml, .xml, compressed .mxl); without it, the "
      "built-in "
      "piece (Romance, bars 1-16)");
  cmd.add_option("--durations", o.durations,
                 "For a tab: file of note lengths in beats, one per note event (else a rhythm line or the spacing)");
  cmd.add_option("--track", o.track, "Only this MIDI track (0-based chunk index)")->check(CLI::NonNegativeNumber);
  cmd.add_option("--channel", o.channel, "Only this MIDI channel (1-16)")->check(CLI::Range(1, 16));
  cmd.add_option("--part", o.parts,
                 "Only this MIDI part: its number in `tab --list-parts` or a name (track or GM program, e.g. piano); "
                 "repeatable. Default: the parts on guitar programs (GM 24-31) when there are any, else all")
      ->expected(1)
      ->allow_extra_args(false)  // one value per --part, so `--part 2 song.mid` leaves the file alone
      ->take_all();
  cmd.add_flag("--drums", o.drums, "Keep channel 10 (drums), left out by default");
  cmd.add_option("--tempo", o.tempo, "Tempo factor (2 = twice as fast)")->check(CLI::Range(0.05, 20.0));
}

void add_guitar_options(CLI::App& cmd, GuitarOptions& o) {
  cmd.add_option("--tuning", o.tuning, "Six strings low to high: E2,A2,D3,G3,B3,E4, MIDI numbers, or letters (DADGBE)");
  cmd.add_option("--frets", o.frets, "Highest fret (default 20)")->check(CLI::Range(1, 36));
  cmd.add_option("--capo", o.capo, "Capo fret (0 = none)")->check(CLI::Range(0, 35));
  cmd.add_option("--guitar", o.preset, "classical (650 mm, nylon) or electric (647.7 mm)")
      ->check(CLI::IsMember({"classical", "electric"}));
  add_choice(cmd, "--out-of-range", o.out_of_range, {"transpose", "skip", "error"}, parse_out_of_range,
             "Notes no string can play: transpose (by octaves), skip, error");
}

void add_fingering_options(CLI::App& cmd, FingeringOptions& o) {
  add_choice(cmd, "--fingering", o.method, {"window", "global", "live", "lowest"}, parse_method,
             "Fingering method: window (Handrix, lookahead W; default), global (exact optimum), "
             "live (each note on arrival), lowest (the lowest-fret baseline)");
  cmd.add_option("--skill", o.skill, "Player: novice, intermediate (default) or expert")
      ->check(CLI::IsMember({"novice", "intermediate", "expert"}));
  cmd.add_option("--hand-size", o.hand_size_mm, "Hand length in mm, wrist crease to middle fingertip (default 190)")
      ->check(CLI::Range(120.0, 260.0));
  cmd.add_option("--lookahead", o.lookahead, "Note events the window mode reads ahead (W; skill default 3/8/12)")
      ->check(CLI::Range(1, 256));
  cmd.add_flag("--refinger", o.refinger, "Choose string/fret/finger anew even where the tab or MusicXML gives them");
  cmd.add_flag("--finger-pass,!--no-finger-pass", o.finger_pass,
               "Window/global: choose the left hand's fingers again a held hand shape at a time (closer to players' "
               "fingers; on by default, --no-finger-pass: the main search's fingers)");
}

fingering::HandrixOptions make_handrix_options(const FingeringOptions& f) {
  fingering::HandrixOptions h = fingering::HandrixOptions::preset(fingering::parse_skill(f.skill), f.hand_size_mm);
  if (f.lookahead) h.lookahead = *f.lookahead;
  h.finger_pass.enabled = f.finger_pass;
  return h;
}

Fretboard make_fretboard(const GuitarOptions& g) {
  GuitarSpec spec = g.preset == "electric" ? GuitarSpec::electric() : GuitarSpec::classical();
  spec.tuning = Tuning::parse(g.tuning, "--tuning");
  spec.frets = g.frets;
  spec.capo = g.capo;
  // (The CLI checks each on its own; the pair here, so that the message names the flag.)
  if (spec.capo >= spec.frets)
    throw InputError("--capo: " + std::to_string(spec.capo) + " must be below the highest fret");
  return Fretboard(spec);
}

bool is_midi_file(const std::string& path) {
  const std::string ext = lower_extension(path);
  return ext == ".mid" || ext == ".midi" || ext == ".kar" || ext == ".smf";
}

midi::ReadOptions midi_read_options(const InputOptions& in) {
  midi::ReadOptions ro;
  ro.track = in.track;
  ro.channel = in.channel;
  ro.include_drums = in.drums;
  ro.parts = in.parts;
  ro.guitar_parts = true;  // people who play a band's file through a guitarist mean its guitar part
  return ro;
}

std::string program_name(const Part& part) {
  return part.channel == 9 ? std::string("drums") : midi::gm_program_name(part.program);
}

std::string describe_part(std::size_t index, const Part& part) {
  std::string s = std::to_string(index + 1);
  if (!part.name.empty()) s += " '" + part.name + "'";
  s += " (" + program_name(part) + ", track " + std::to_string(part.track) + ", channel " +
       std::to_string(part.channel + 1) + ")";
  return s;
}

std::string part_selection_line(const Score& score) {
  if (score.parts.empty()) return {};
  std::string played, left;
  std::size_t n_played = 0;
  for (std::size_t i = 0; i < score.parts.size(); ++i) {
    std::string& list = score.parts[i].played ? played : left;
    n_played += score.parts[i].played;
    list += (list.empty() ? "" : ", ") + describe_part(i, score.parts[i]);
  }
  const bool any_guitar =
      std::any_of(score.parts.begin(), score.parts.end(), [](const Part& p) { return midi::is_guitar_part(p); });
  switch (score.part_selection) {
    case PartSelection::kGuitarParts:
      return "playing the guitar part" + std::string(n_played > 1 ? "s " : " ") + played + "; left out " + left +
             " (--list-parts lists them, --part N|NAME picks others)";
    case PartSelection::kChosen:
      return "playing " + (played.empty() ? std::string("none of the parts") : played) +
             (left.empty() ? "" : "; left out " + left);
    case PartSelection::kAll:
      if (any_guitar) return {};  // every part is a guitar part: nothing to say
      return "no guitar part (GM programs 24-31, or a track named guitar): playing " +
             (score.parts.size() == 1 ? std::string("the file's one part")
                                      : "all " + std::to_string(n_played) + " parts") +
             (left.empty() ? "" : " (left out " + left + ")");
  }
  return {};
}

Score load_score(const InputOptions& in, const Fretboard& board, OutOfRange policy) {
  Score score;
  std::string source = in.file.empty() ? "built-in piece" : in.file;
  if (in.file.empty()) {
    score = builtin_romance();
  } else {
    // Every reader below opens the file itself; a directory is refused here, once, by name (some
    // streams would otherwise report a bare "basic_filebuf::underflow").
    for (const std::string* f : {&in.file, &in.durations}) {
      std::error_code ec;
      if (!f->empty() && std::filesystem::is_directory(*f, ec)) throw InputError(*f + ": is a directory, not a file");
    }
    const std::string ext = lower_extension(in.file);
    if (is_midi_file(in.file)) {
      score = midi::read_smf_file(in.file, midi_read_options(in));
      if (const std::string line = part_selection_line(score); !line.empty())
        std::cerr << "guitarist: parts: " << line << '\n';
    } else if (!in.parts.empty()) {
      throw InputError(in.file + ": --part applies to MIDI files (their tracks and channels) only");
    } else if (ext == ".txt" || ext == ".tab") {
      tabs::TabReadOptions to;
      if (!in.durations.empty()) to.durations_beats = tabs::read_durations_file(in.durations);
      tabs::TabInfo info;
      score = tabs::read_ascii_tab_file(in.file, to, &info);
      if (info.capo && info.capo != board.spec().capo)
        score.warnings.push_back("run with --capo " + std::to_string(info.capo) + " to keep the tab's frets");
    } else if (ext == ".musicxml" || ext == ".xml" || ext == ".mxl") {
      score = tabs::read_musicxml_file(in.file);
    } else {
      throw InputError(in.file + ": unknown file type '" + ext +
                       "' (expected .mid, .txt, .tab, .musicxml, .xml or .mxl)");
    }
  }
  if (!in.durations.empty() && lower_extension(in.file) != ".txt" && lower_extension(in.file) != ".tab")
    throw InputError(in.durations + ": --durations applies to ASCII tabs (.txt, .tab) only");
  if (in.tempo != 1.0) scale_tempo(score, in.tempo);
  fit_to_range(score, board, policy, source);
  // The per-note warnings of the readers (and of the range fit) are cut after 20 lines; what
  // make_playable changed is a few summary lines, always printed.
  const std::size_t per_note = score.warnings.size();
  make_playable(score, board);
  print_warnings(source, {score.warnings.begin(), score.warnings.begin() + static_cast<std::ptrdiff_t>(per_note)});
  print_warnings(source, {score.warnings.begin() + static_cast<std::ptrdiff_t>(per_note), score.warnings.end()});
  return score;
}

fingering::Plan make_plan(const Score& score, const Fretboard& board, const FingeringOptions& f) {
  if (!f.refinger) {
    std::string why;
    if (auto given = plan_from_score(score, board, &why)) {
      // Strings and frets from the file, and the fingers it gives; the stopped notes it gives none
      // are fingered by the finger pass around those.
      const bool unfingered =
          std::any_of(score.notes.begin(), score.notes.end(), [](const Note& n) { return n.fret > 0 && n.finger < 1; });
      if (unfingered) fingering::finger_given(score, board, *given, make_handrix_options(f));
      return *given;
    }
    if (!why.empty()) {
      fingering::Plan p = fingering::plan_with(f.method, score, board, make_handrix_options(f));
      p.warnings.insert(p.warnings.begin(), "the file's fingering is not used: " + why);
      return p;
    }
  }
  return fingering::plan_with(f.method, score, board, make_handrix_options(f));
}

std::optional<fingering::Plan> plan_from_score(const Score& score, const Fretboard& board, std::string* why) {
  auto fail = [&](const std::string& w) -> std::optional<fingering::Plan> {
    if (why) *why = w;
    return std::nullopt;
  };
  if (score.notes.empty()) return std::nullopt;
  std::size_t given = 0;
  for (const Note& n : score.notes) given += n.string >= 1 && n.fret >= 0;
  if (given == 0) return std::nullopt;  // nothing stated: not a failure
  fingering::Plan plan;
  plan.method = fingering::Method::kGiven;
  plan.notes.resize(score.notes.size());
  bool index_next = true;
  for (const auto& event : fingering::group_events(score)) {
    int low = 0;  // lowest fretted fret of the event: where the index finger lies
    for (std::size_t i : event) {
      const Note& n = score.notes[i];
      if (n.string < 1 || n.string > kStrings || n.fret < 0)
        return fail("the note at " + std::to_string(n.onset_s) + " s has no string/fret (use --refinger)");
      if (n.fret > board.max_fret() || board.pitch(n.string, n.fret) != n.pitch)
        return fail("string " + std::to_string(n.string) + " fret " + std::to_string(n.fret) + " does not sound " +
                    note_name(n.pitch) + " on this guitar at " + std::to_string(n.onset_s) +
                    " s (check --tuning and --capo against the file's)");
      if (n.fret > 0 && (low == 0 || n.fret < low)) low = n.fret;
    }
    for (std::size_t i : event) {
      const Note& n = score.notes[i];
      fingering::NoteFingering& f = plan.notes[i];
      f.string = n.string;
      f.fret = n.fret;
      f.hand_position = low > 0 ? low : 1;
      f.finger = n.finger >= 0 ? n.finger : n.fret == 0 ? 0 : std::clamp(n.fret - f.hand_position + 1, 1, 4);
      if (n.string >= 4)
        f.pluck = fingering::PluckFinger::kThumb;
      else
        f.pluck = index_next ? fingering::PluckFinger::kIndex : fingering::PluckFinger::kMiddle,
        index_next = !index_next;
    }
  }
  return plan;
}

void apply_plan(Score& score, const fingering::Plan& plan) {
  for (std::size_t i = 0; i < score.notes.size() && i < plan.notes.size(); ++i) {
    score.notes[i].string = plan.notes[i].string;
    score.notes[i].fret = plan.notes[i].fret;
    score.notes[i].finger = plan.notes[i].finger;
  }
}

void print_warnings(const std::string& source, const std::vector<std::string>& warnings, std::size_t limit) {
  for (std::size_t i = 0; i < warnings.size() && i < limit; ++i)
    std::cerr << "guitarist: warning: " << source << ": " << warnings[i] << '\n';
  if (warnings.size() > limit)
    std::cerr << "guitarist: warning: " << source << ": ... and " << warnings.size() - limit << " more warnings\n";
}

}  // namespace gtr::app
