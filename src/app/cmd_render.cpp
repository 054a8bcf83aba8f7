// `guitarist render [FILE] -o out.wav`: the piece played offline to a WAV file.
#include <iostream>
#include <memory>

#include "commands.h"
#include "gtr/core/error.h"
#include "gtr/synth/guitar_synth.h"
#include "gtr/synth/wav_file.h"
#include "options.h"
#include "pipeline.h"

namespace gtr::app {

namespace {

struct RenderOptions {
  InputOptions input;
  GuitarOptions guitar;
  FingeringOptions fingering;
  PerformanceOptions performance;
  std::string output;
  double rate = 48000.0;
};

void run_render(const RenderOptions& o) {
  const auto p = run_pipeline(o.input, o.guitar, o.fingering, o.performance);
  const Score& score = p->score;
  const synth::SynthConfig config = make_synth_config(p->board, o.rate, o.performance);
  const auto samples = synth::render_offline(p->performance.events, config);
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
  add_performance_options(*cmd, o->performance);
  cmd->callback([o] { run_render(*o); });
}

}  // namespace gtr::app
