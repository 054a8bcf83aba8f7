// The `guitarist` command: parses the command line and runs one subcommand. Errors in input end
// the program with a one-line message naming the file and a non-zero exit.
#include <CLI/CLI.hpp>

#include <iostream>

#include "commands.h"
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
  gtr::app::register_eval_command(app);
  gtr::app::register_pose_command(app);
  gtr::app::register_live_command(app);

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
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
