// `guitarist render [FILE] -o out.wav`: the piece played offline to a WAV file.
#include <iostream>
#include <memory>

#include "commands.h"
#include "gtr/core/error.h"
#include "gtr/perform/ideal_performance.h"
#include "gtr/synth/guitar_synth.h"
#include "gtr/synth/wav_file.h"
#include "options.h"

namespace gtr::app {

namespace {

struct RenderOptions {
  InputOptions input;
  GuitarOptions guitar;
  FingeringOptions fingering;
  std::string output;
  double rate = 48000.0;
  std::string strings = "nylon";
  std::string attack = "finger";
};

void run_render(const RenderOptions& o) {
  const Fretboard board = make_fretboard(o.guitar);
  const Score score = load_score(o.input, board, parse_out_of_range(o.guitar.out_of_range));
  const fingering::Plan plan = make_plan(score, board, o.fingering);
  print_warnings(o.input.file.empty() ? "built-in piece" : o.input.file, plan.warnings);
  const auto events = perform::ideal_performance(score, plan, board);
  synth::SynthConfig config;
  config.sample_rate = o.rate;
  config.strings = *synth::parse_string_set(o.strings);
  config.attack = *synth::parse_attack(o.attack);
  for (int s = 1; s <= kStrings; ++s)  // sounding open strings, capo included
    config.tuning.open_pitch[static_cast<std::size_t>(s - 1)] = board.open_pitch(s);
  config.scale_length_mm = board.spec().scale_length_mm;
  const auto samples = synth::render_offline(events, config);
  synth::write_wav(o.output, samples, o.rate);
  std::cerr << "guitarist: wrote " << o.output << " (" << score.notes.size() << " notes, "
            << static_cast<double>(samples.size()) / o.rate << " s at " << o.rate << " Hz)\n";
}

}  // namespace

void register_render_command(CLI::App& app) {
  auto o = std::make_shared<RenderOptions>();
  CLI::App* cmd = app.add_subcommand("render", "Play the piece offline into a WAV file");
  add_input_options(*cmd, o->input);
  add_guitar_options(*cmd, o->guitar);
  add_fingering_options(*cmd, o->fingering);
  cmd->add_option("-o,--output", o->output, "Output file (.wav)")->required();
  cmd->add_option("--rate", o->rate, "Sample rate in Hz (default 48000)")->check(CLI::Range(8000.0, 192000.0));
  cmd->add_option("--strings", o->strings, "String set: nylon (default) or steel")
      ->check(CLI::IsMember({"nylon", "steel"}));
  cmd->add_option("--attack", o->attack, "Right hand: finger (default) or nail")
      ->check(CLI::IsMember({"finger", "nail"}));
  cmd->callback([o] { run_render(*o); });
}

}  // namespace gtr::app
