// `guitarist tab [FILE]`: the fingering as ASCII tablature or as the CSV contract.
#include <iostream>
#include <memory>
#include <sstream>

#include "commands.h"
#include "gtr/core/atomic_file.h"
#include "gtr/tabs/tab_writer.h"
#include "options.h"

namespace gtr::app {

namespace {

struct TabOptions {
  InputOptions input;
  GuitarOptions guitar;
  FingeringOptions fingering;
  std::string format = "ascii";
  std::string output;  // empty = stdout
};

void run_tab(const TabOptions& o) {
  const Fretboard board = make_fretboard(o.guitar);
  Score score = load_score(o.input, board, parse_out_of_range(o.guitar.out_of_range));
  const fingering::Plan plan = make_plan(score, board, o.fingering);
  print_warnings(o.input.file.empty() ? "built-in piece" : o.input.file, plan.warnings);
  apply_plan(score, plan);
  std::ostringstream text;
  if (o.format == "csv") {
    tabs::write_csv(text, score);
  } else {
    if (!score.title.empty()) text << score.title << "\n\n";
    tabs::write_ascii_tab(text, score, board.spec().tuning);
  }
  if (o.output.empty()) std::cout << text.str() << std::flush;
  else write_file_atomically(o.output, text.str());
}

}  // namespace

void register_tab_command(CLI::App& app) {
  auto o = std::make_shared<TabOptions>();
  CLI::App* cmd = app.add_subcommand("tab", "Print the fingering as tablature (ascii) or one row per note (csv)");
  add_input_options(*cmd, o->input);
  add_guitar_options(*cmd, o->guitar);
  add_fingering_options(*cmd, o->fingering);
  cmd->add_option("--format", o->format, "ascii or csv (onset_s,pitch,string,fret,finger)")
      ->check(CLI::IsMember({"ascii", "csv"}));
  cmd->add_option("-o,--output", o->output, "Write to this file instead of standard output");
  cmd->callback([o] { run_tab(*o); });
}

}  // namespace gtr::app
