// The `guitarist` command: parses the command line and runs one subcommand. Errors in input end
// the program with a one-line message naming the file and a non-zero exit.
#include <CLI/CLI.hpp>
#include <iostream>
#include <string>
#include <vector>

#include "commands.h"
#include "gtr/core/atomic_file.h"
#include "gtr/core/error.h"
#include "signals.h"

int main(int argc, char** argv) {
  gtr::app::install_signal_handlers();

  CLI::App app{"guitarist: an animated guitarist that plays MIDI and tablature, and sounds only what its hands reach"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "guitarist 0.1.0");
  gtr::app::register_tab_command(app);
  gtr::app::register_render_command(app);
  gtr::app::register_play_command(app);
  gtr::app::register_compare_command(app);
  gtr::app::register_transcribe_command(app);
  gtr::app::register_eval_command(app);
  gtr::app::register_pose_command(app);
  gtr::app::register_live_command(app);
  gtr::app::register_batch_command(app);

  // Every output file of every command is refused before any work (or any device is opened) when
  // its folder does not exist, it is a directory or the folder is not writable: one line naming it.
  for (CLI::App* cmd : app.get_subcommands([](CLI::App*) { return true; })) {
    std::vector<CLI::Option*> outputs;
    for (const char* name : {"--output", "--report", "--record", "--bvh"})
      if (CLI::Option* opt = cmd->get_option_no_throw(name); opt && opt->get_expected_min() > 0)
        outputs.push_back(opt);  // not batch's --bvh flag
    if (outputs.empty()) continue;
    cmd->parse_complete_callback([outputs] {
      for (const CLI::Option* opt : outputs)
        if (opt->count()) gtr::check_output_path(opt->as<std::string>());
    });
  }

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    // CLI11 checks required arguments before left-over ones, so `compare --typo` would blame the
    // missing positional: what the user typed wrong is the better one line.
    const std::vector<std::string> extras = app.remaining(true);
    if (!dynamic_cast<const CLI::ExtrasError*>(&e) && !extras.empty()) {
      if (app.get_subcommands().empty() && extras.front().rfind('-', 0) != 0)
        std::cerr << "guitarist: unknown command '" << extras.front() << "' (see guitarist --help)\n";
      else
        std::cerr << "guitarist: " << CLI::ExtrasError(extras).what() << " (see guitarist "
                  << (app.get_subcommands().empty() ? std::string() : app.get_subcommands().front()->get_name() + " ")
                  << "--help)\n";
      return 2;
    }
    std::cerr << "guitarist: " << e.what() << " (see guitarist --help)\n";
    return 2;
  } catch (const gtr::InputError& e) {
    std::cerr << "guitarist: " << e.what() << '\n';
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "guitarist: error: " << e.what() << '\n';
    return 1;
  }
  return 0;
}
