// `guitarist tab [FILE]`: the fingering as ASCII tablature or as the CSV contract.
#include <cstdio>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>

#include "commands.h"
#include "gtr/core/atomic_file.h"
#include "gtr/core/error.h"
#include "gtr/core/text.h"
#include "gtr/midi/smf_reader.h"
#include "gtr/tabs/musicxml.h"
#include "gtr/tabs/tab_writer.h"
#include "options.h"
#include "pipeline.h"
#include "signals.h"

namespace gtr::app {

namespace {

struct TabOptions {
  // The optimiser's plan as it is, unless asked (render and play rehearse by default).
  PipelineOptions pipeline = [] {
    PipelineOptions p;
    p.performance.rehearse = 0;
    return p;
  }();
  std::string format = "ascii";
  std::string output;       // empty = stdout
  bool right_hand = false;  // ascii: p/i/m/a letters above the staff
  bool list_parts = false;
};

// --list-parts: one row per part of a MIDI file, and which of them the options would play.
void list_parts(const InputOptions& in) {
  if (in.file.empty()) throw InputError("--list-parts needs a MIDI file");
  if (!is_midi_file(in.file))
    throw InputError(
        in.file +
        ": --list-parts lists the tracks and channels of a MIDI file (.mid); a tab or MusicXML file is one part");
  const Score score = midi::read_smf_file(in.file, midi_read_options(in));
  std::ostringstream out;
  out << "part  track  channel  program                          notes  range        plays  name\n";
  char row[160];
  for (std::size_t i = 0; i < score.parts.size(); ++i) {
    const Part& p = score.parts[i];
    const std::string program =
        p.channel == 9 ? program_name(p) : (p.program < 0 ? "-" : std::to_string(p.program)) + " " + program_name(p);
    const std::string range = note_name(p.lowest) + "-" + note_name(p.highest);
    std::snprintf(row, sizeof row, "%-4zu  %-5d  %-7d  %-31s  %5d  %-11s  %-5s  ", i + 1, p.track, p.channel + 1,
                  program.c_str(), p.notes, range.c_str(), p.played ? "yes" : "no");
    out << row << p.name << '\n';
  }
  if (score.parts.empty()) out << "(no notes)\n";
  std::cout << out.str() << std::flush;
  if (const std::string line = part_selection_line(score); !line.empty())
    std::cerr << "guitarist: parts: " << line << '\n';
}

// Everything the plan knows, one object per note (for tools and the viewer).
void write_json(std::ostream& out, const Score& score, const fingering::Plan& plan) {
  nlohmann::ordered_json j;
  j["title"] = score.title;
  if (!score.parts.empty()) {
    auto& parts = j["parts"] = nlohmann::ordered_json::array();
    for (const Part& p : score.parts)
      parts.push_back({{"track", p.track},
                       {"channel", p.channel + 1},
                       {"program", p.program},
                       {"program_name", program_name(p)},
                       {"name", p.name},
                       {"notes", p.notes},
                       {"lowest", p.lowest},
                       {"highest", p.highest},
                       {"played", p.played}});
  }
  j["method"] = fingering::to_string(plan.method);
  j["warnings"] = plan.warnings;
  auto& notes = j["notes"] = nlohmann::ordered_json::array();
  for (std::size_t i = 0; i < score.notes.size() && i < plan.notes.size(); ++i) {
    const Note& n = score.notes[i];
    const fingering::NoteFingering& f = plan.notes[i];
    notes.push_back({{"onset_s", n.onset_s},
                     {"duration_s", n.duration_s},
                     {"pitch", n.pitch},
                     {"velocity", n.velocity},
                     {"string", f.string},
                     {"fret", f.fret},
                     {"finger", f.finger},
                     {"hand_position", f.hand_position},
                     {"barre", f.barre},
                     {"pluck", std::string(1, static_cast<char>(f.pluck))},
                     {"cost", f.cost}});
  }
  out << j.dump(1, ' ', false, nlohmann::json::error_handler_t::replace) << '\n';
}

void run_tab(const TabOptions& o) {
  if (o.list_parts) return list_parts(o.pipeline.input);
  if (!o.output.empty()) check_output_path(o.output), set_interrupted_output(o.output);
  const Fretboard board = make_fretboard(o.pipeline.guitar);
  Score score = load_score(o.pipeline.input, board, o.pipeline.guitar.out_of_range);
  const std::string source = o.pipeline.input.file.empty() ? "built-in piece" : o.pipeline.input.file;
  fingering::Plan plan;
  if (o.pipeline.performance.rehearse > 0) {  // the fingering the hands played best, as render would play it
    plan = std::move(plan_and_stream(score, board, o.pipeline, make_body(o.pipeline.fingering), source).plan);
  } else {
    plan = make_plan(score, board, o.pipeline.fingering);
    print_warnings(source, plan.warnings);
  }
  apply_plan(score, plan);
  std::ostringstream text;
  if (o.format == "csv") {
    tabs::write_csv(text, score);
  } else if (o.format == "json") {
    write_json(text, score, plan);
  } else if (o.format == "musicxml") {
    tabs::MusicXmlWriteOptions mo;
    mo.capo = board.spec().capo;
    tabs::write_musicxml(text, score, board.spec().tuning, mo);
  } else {
    if (!score.title.empty()) text << text::valid_utf8(score.title) << "\n\n";
    std::string picks;
    for (const auto& f : plan.notes) picks += static_cast<char>(f.pluck);
    tabs::AsciiTabOptions ao;
    if (o.right_hand) ao.right_fingers = picks.c_str();
    tabs::write_ascii_tab(text, score, board.spec().tuning, ao);
  }
  if (o.output.empty())
    std::cout << text.str() << std::flush;
  else
    write_file_atomically(o.output, text.str());
}

}  // namespace

void register_tab_command(CLI::App& app) {
  auto o = std::make_shared<TabOptions>();
  CLI::App* cmd = app.add_subcommand("tab", "Print the fingering as tablature (ascii) or one row per note (csv)");
  add_input_options(*cmd, o->pipeline.input);
  add_guitar_options(*cmd, o->pipeline.guitar);
  add_fingering_options(*cmd, o->pipeline.fingering);
  add_rehearse_option(*cmd, o->pipeline.performance.rehearse);
  cmd->add_option("--format", o->format,
                  "ascii, csv (onset_s,pitch,string,fret,finger), json (everything the plan holds) or musicxml "
                  "(a tablature staff, rhythm quantised to 16ths)")
      ->check(CLI::IsMember({"ascii", "csv", "json", "musicxml"}));
  cmd->add_flag("--right-hand", o->right_hand, "ascii: write the plucking fingers (p i m a) above the staff");
  cmd->add_option("-o,--output", o->output, "Write to this file instead of standard output");
  cmd->add_flag("--list-parts", o->list_parts,
                "MIDI: list the parts (track, channel, GM program, notes, range, whether they play) and stop");
  cmd->callback([o] { run_tab(*o); });
}

}  // namespace gtr::app
