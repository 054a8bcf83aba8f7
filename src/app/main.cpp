// The `guitarist` command: parses the command line and runs one subcommand. Errors in input end
// the program with a one-line message naming the file and a non-zero exit.
#include <CLI/CLI.hpp>

#include <csignal>
#include <cstdlib>
#include <iostream>
#include <unistd.h>

#include "commands.h"
#include "gtr/core/atomic_file.h"
#include "gtr/core/error.h"

namespace {

extern "C" void on_terminate_signal(int sig) {
  // Only async-signal-safe calls here: unlink the half-written outputs, then leave.
  gtr::remove_temporaries_from_signal_handler();
  const char msg[] = "guitarist: interrupted\n";
  [[maybe_unused]] auto n = ::write(2, msg, sizeof msg - 1);
  ::_exit(128 + sig);
}

}  // namespace

int main(int argc, char** argv) {
  std::signal(SIGINT, on_terminate_signal);
  std::signal(SIGTERM, on_terminate_signal);

  CLI::App app{"guitarist: an animated guitarist that plays MIDI and tablature, and sounds only what its hands reach"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "guitarist 0.1.0");
  gtr::app::register_tab_command(app);
  gtr::app::register_render_command(app);
  gtr::app::register_compare_command(app);
  gtr::app::register_eval_command(app);
  gtr::app::register_pose_command(app);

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
