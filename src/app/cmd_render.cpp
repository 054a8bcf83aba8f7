// `guitarist render [FILE] -o out.wav`: the piece played offline to a WAV file.
// `-o out.mp4` (.mkv, .mov): the animated guitarist with the same audio (render stage, ffmpeg);
// `--frames DIR`: PNG frames.
#include <cstdio>
#include <iostream>
#include <memory>
#include <span>

#include "commands.h"
#include "gtr/core/atomic_file.h"
#include "gtr/core/error.h"
#include "gtr/synth/guitar_synth.h"
#include "gtr/synth/wav_file.h"
#include "options.h"
#include "pipeline.h"
#include "signals.h"

namespace gtr::app {

namespace {

struct RenderOptions {
  PipelineOptions pipeline;
  std::string output;
  double rate = 48000.0;
  std::string resolution = "1280x720";  // video: WxH
  double fps = 60.0;
  std::string frames_dir;  // --frames DIR: PNG frames
  std::string camera = "audience";
};

void print_written(const RenderOptions& o, const Score& score, std::size_t frames) {
  std::cerr << "guitarist: wrote " << o.output << " (" << score.notes.size() << " notes, "
            << static_cast<double>(frames) / o.rate << " s at " << o.rate << " Hz)\n";
}

void run_render(const RenderOptions& o) {
  if (o.output.empty() && o.frames_dir.empty())
    throw InputError("render: give -o FILE (.wav, .mp4, .mkv, .mov) or --frames DIR");
  if (!o.output.empty()) check_output_path(o.output);  // refuse before the work, not after it
  set_interrupted_output(o.output.empty() ? o.frames_dir : o.output);
  // A WAV alone: the hands play a window at a time, as `play` does, and the synth renders each
  // window's events into the file as they come.
  const bool picture = is_video(o.output) || !o.frames_dir.empty();
  if (!picture && o.pipeline.performance.mode == PerformanceMode::kHands) {
    const synth::SynthConfig config =
        make_synth_config(make_fretboard(o.pipeline.guitar), o.rate, o.pipeline.performance);
    synth::WavWriter wav(o.output, o.rate);
    synth::OfflineRenderer synth(config, [&](std::span<const float> chunk) { wav.write(chunk); });
    const auto p = run_pipeline(
        o.pipeline, [&](const perform::StreamChunk& c) { synth.add(c.events, c.events_until_s); }, false);
    const std::size_t frames = synth.finish();
    wav.commit();
    print_written(o, p->score, frames);
    return;
  }
  // The video performs the hands again as its frames reach them (write_video): none kept here.
  const auto p = run_pipeline(o.pipeline);
  const Score& score = p->score;
  const synth::SynthConfig config = make_synth_config(p->board, o.rate, o.pipeline.performance);
  if (is_video(o.output) || !o.frames_dir.empty()) {
#ifdef GTR_WITH_RENDER
    write_video(VideoOutput{o.output, o.rate, o.resolution, o.fps, o.frames_dir, o.camera}, o.pipeline, *p, config);
    if (is_video(o.output) || o.output.empty()) return;
#else
    throw InputError("render: video and --frames need a build with GTR_WITH_RENDER=ON");
#endif
  }
  print_written(o, score, stream_wav(o.output, *p, config, o.rate));
}

}  // namespace

void register_render_command(CLI::App& app) {
  auto o = std::make_shared<RenderOptions>();
  CLI::App* cmd = app.add_subcommand("render", "Play the piece offline into a WAV file");
  add_input_options(*cmd, o->pipeline.input);
  add_guitar_options(*cmd, o->pipeline.guitar);
  add_fingering_options(*cmd, o->pipeline.fingering);
  cmd->add_option("-o,--output", o->output, "Output file: .wav (audio), .mp4/.mkv/.mov (video with the audio)");
  cmd->add_option("--resolution", o->resolution, "Video size WxH (default 1280x720)");
  cmd->add_option("--fps", o->fps, "Video frames per second (default 60)")->check(CLI::Range(1.0, 240.0));
  cmd->add_option("--frames", o->frames_dir, "Write PNG frames into this folder");
  cmd->add_option("--camera", o->camera, "Video camera: audience (default), player, closeup, side");
  cmd->add_option("--rate", o->rate, "Sample rate in Hz (default 48000)")->check(CLI::Range(8000.0, 192000.0));
  add_performance_options(*cmd, o->pipeline.performance);
  cmd->callback([o] { run_render(*o); });
}

}  // namespace gtr::app
