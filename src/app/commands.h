// Each command registers its CLI11 subcommand; the callback runs it. One file per command.
#pragma once

#include <CLI/CLI.hpp>

namespace gtr::app {

void register_tab_command(CLI::App& app);
void register_render_command(CLI::App& app);
void register_play_command(CLI::App& app);
void register_compare_command(CLI::App& app);
void register_transcribe_command(CLI::App& app);
void register_eval_command(CLI::App& app);
void register_pose_command(CLI::App& app);
void register_live_command(CLI::App& app);
void register_batch_command(CLI::App& app);

}  // namespace gtr::app
