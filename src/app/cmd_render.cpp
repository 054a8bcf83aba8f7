// `guitarist render [FILE] -o out.wav`: the piece played offline to a WAV file.
// `-o out.mp4` (.mkv, .mov): the animated guitarist with the same audio (render stage, ffmpeg);
// `--frames DIR`: PNG frames.
#include <cstdio>
#include <iostream>
#include <memory>
#include <span>

#include "commands.h"
#include "signals.h"
#include "gtr/core/atomic_file.h"
#include "gtr/core/error.h"
#include "gtr/synth/guitar_synth.h"
#include "gtr/synth/wav_file.h"
#include "options.h"
#include "pipeline.h"
#ifdef GTR_WITH_RENDER
#include "gtr/render/performance_frames.h"
#include "gtr/render/video.h"
#endif

namespace gtr::app {

namespace {

struct RenderOptions {
  InputOptions input;
  GuitarOptions guitar;
  FingeringOptions fingering;
  PerformanceOptions performance;
  std::string output;
  double rate = 48000.0;
  std::string resolution = "1280x720";  // video: WxH
  double fps = 60.0;
  std::string frames_dir;               // --frames DIR: PNG frames
  std::string camera = "audience";
};

bool is_video(const std::string& path) {
  const auto dot = path.rfind('.');
  std::string e = dot == std::string::npos ? "" : path.substr(dot);
  for (char& c : e) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return e == ".mp4" || e == ".mkv" || e == ".mov";
}

#ifdef GTR_WITH_RENDER
// The picture of the same performance the samples are rendered from; for a video file the audio
// reaches ffmpeg through a temporary WAV beside the output, streamed like a WAV output.
void write_video(const RenderOptions& o, const Pipeline& p, const synth::SynthConfig& config) {
  render::VideoOptions v;
  if (std::sscanf(o.resolution.c_str(), "%dx%d", &v.width, &v.height) != 2)
    throw InputError("--resolution: expected WxH such as 1280x720, got '" + o.resolution + "'");
  const auto cam = render::parse_camera_preset(o.camera);
  if (!cam) throw InputError("--camera: expected audience, player, closeup or side, got '" + o.camera + "'");
  v.camera = *cam;
  v.fps = o.fps;
  v.frames_dir = o.frames_dir;
  v.duration_s = static_cast<double>(synth::offline_frames(p.performance.events, config)) / o.rate;
  std::string wav;
  if (is_video(o.output)) {
    v.output_path = o.output;
    wav = temporary_name_for(o.output) + ".wav";
    register_temporary(wav);
    try {
      stream_wav(wav, p, config, o.rate);
    } catch (const std::exception& e) {  // a full disk: the user knows the video's name, not ours
      std::remove(wav.c_str()), unregister_temporary(wav);
      throw InputError(o.output + ": not written: its audio track could not be written (" + e.what() + ")");
    }
    v.audio_wav = wav;
  }
  std::vector<int> outcomes;
  for (const auto& n : p.performance.notes) outcomes.push_back(n.status == perform::NoteStatus::kHit ? 1 : -1);
  const fingering::HandrixOptions h = make_handrix_options(o.fingering);
  render::HudInfo hud{p.score.title.empty() ? (o.input.file.empty() ? "built-in piece" : o.input.file) : p.score.title,
                      o.fingering.skill, o.fingering.method == fingering::Method::kWindow ? h.lookahead : 0, fingering::to_string(o.fingering.method)};
  try {
    const render::PerformanceFrames frames(p.score, p.plan, p.board, p.motion.get(), p.performance.events, hud, outcomes,
                                           p.motion_options);
    const render::VideoStats st = render::render_performance_video(frames, v);
    std::cerr << "guitarist: wrote " << (v.output_path.empty() ? v.frames_dir : v.output_path) << " (" << st.frames << " frames "
              << v.width << "x" << v.height << " at " << v.fps << " fps, " << v.duration_s << " s, rendered in " << st.wall_s
              << " s: " << v.duration_s / st.wall_s << "x real time)\n";
  } catch (...) {
    if (!wav.empty()) std::remove(wav.c_str()), unregister_temporary(wav);
    throw;
  }
  if (!wav.empty()) std::remove(wav.c_str()), unregister_temporary(wav);
}
#endif

void run_render(const RenderOptions& o) {
  if (o.output.empty() && o.frames_dir.empty()) throw InputError("render: give -o FILE (.wav, .mp4, .mkv, .mov) or --frames DIR");
  if (!o.output.empty()) check_output_path(o.output);  // refuse before the work, not after it
  set_interrupted_output(o.output.empty() ? o.frames_dir : o.output);
  const auto p = run_pipeline(o.input, o.guitar, o.fingering, o.performance);
  const Score& score = p->score;
  const synth::SynthConfig config = make_synth_config(p->board, o.rate, o.performance);
  if (is_video(o.output) || !o.frames_dir.empty()) {
#ifdef GTR_WITH_RENDER
    write_video(o, *p, config);
    if (is_video(o.output) || o.output.empty()) return;
#else
    throw InputError("render: video and --frames need a build with GTR_WITH_RENDER=ON");
#endif
  }
  const std::size_t frames = stream_wav(o.output, *p, config, o.rate);
  std::cerr << "guitarist: wrote " << o.output << " (" << score.notes.size() << " notes, "
            << static_cast<double>(frames) / o.rate << " s at " << o.rate << " Hz)\n";
}

}  // namespace

void register_render_command(CLI::App& app) {
  auto o = std::make_shared<RenderOptions>();
  CLI::App* cmd = app.add_subcommand("render", "Play the piece offline into a WAV file");
  add_input_options(*cmd, o->input);
  add_guitar_options(*cmd, o->guitar);
  add_fingering_options(*cmd, o->fingering);
  cmd->add_option("-o,--output", o->output, "Output file: .wav (audio), .mp4/.mkv/.mov (video with the audio)");
  cmd->add_option("--resolution", o->resolution, "Video size WxH (default 1280x720)");
  cmd->add_option("--fps", o->fps, "Video frames per second (default 60)")->check(CLI::Range(1.0, 240.0));
  cmd->add_option("--frames", o->frames_dir, "Write PNG frames into this folder");
  cmd->add_option("--camera", o->camera, "Video camera: audience (default), player, closeup, side");
  cmd->add_option("--rate", o->rate, "Sample rate in Hz (default 48000)")->check(CLI::Range(8000.0, 192000.0));
  add_performance_options(*cmd, o->performance);
  cmd->callback([o] { run_render(*o); });
}

}  // namespace gtr::app
