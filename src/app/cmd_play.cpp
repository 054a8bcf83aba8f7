// `guitarist play [FILE]`: the whole pipeline in real time. The hands' performance is computed
// first (it is deterministic), then its events stream to the RtAudio output on the audio clock.
// Keys: space pauses, left/right seek 5 s, + and - change the tempo, q quits; Ctrl-C stops cleanly.
#include <chrono>
#include <csignal>
#include <cstdlib>
#include <cstdio>
#include <iostream>
#include <memory>
#include <stdexcept>
#include <thread>
#include <unistd.h>

#include "commands.h"
#include "gtr/core/error.h"
#include "gtr/perform/transport.h"
#include "options.h"
#include "pipeline.h"
#include "signals.h"
#include "terminal_keys.h"

#ifdef GTR_WITH_AUDIO
#include "gtr/synth/realtime_output.h"
#include "realtime_common.h"
#endif
#ifdef GTR_WITH_RENDER
#include "app_window.h"
#include "gtr/render/performance_frames.h"
#include "gtr/render/window.h"
#endif

namespace gtr::app {

namespace {

struct PlayOptions {
  InputOptions input;
  GuitarOptions guitar;
  FingeringOptions fingering;
  PerformanceOptions performance = [] {
    PerformanceOptions p;
    p.rehearse = kPlayRehearsalRounds;  // play waits for the rehearsal before the first sound
    return p;
  }();
  std::string audio_api;  // empty: the first API that works
  unsigned buffer = 256;
  std::string device;
  double rate = 48000.0;
  bool no_window = false;
  bool quiet = false;
};

#ifdef GTR_WITH_AUDIO
void run_play(const PlayOptions& o) {
  const auto p = run_pipeline(o.input, o.guitar, o.fingering, o.performance);
  const synth::SynthConfig config = make_synth_config(p->board, o.rate, o.performance);
  synth::AudioOutputOptions ao;
  ao.api = o.audio_api;
  ao.buffer_frames = o.buffer;
  set_output_device(o.device, ao);
  std::unique_ptr<synth::RealtimeOutput> out;
  try {
    out = std::make_unique<synth::RealtimeOutput>(config, ao);
    out->start();
  } catch (const InputError&) {
    throw;
  } catch (const std::exception& e) {
    throw InputError(std::string("no audio output (") + e.what() +
                     "); use `guitarist render FILE -o out.wav` to get a file");
  }
  set_soft_stop(true);
  TerminalKeys keys;
#ifdef GTR_WITH_RENDER
  // The window, when there is a display: drawn on this (main) thread from the same poses.
  std::unique_ptr<render::PerformanceFrames> frames;
  std::unique_ptr<render::Window> window;
  if (!o.no_window && has_display()) {
    std::vector<int> outcomes;
    for (const auto& n : p->performance.notes) outcomes.push_back(n.status == perform::NoteStatus::kHit ? 1 : -1);
    const fingering::HandrixOptions h = make_handrix_options(o.fingering);
    render::HudInfo hud{p->score.title.empty() ? "built-in piece" : p->score.title, o.fingering.skill,
                        o.fingering.method == fingering::Method::kWindow ? h.lookahead : 0, fingering::to_string(o.fingering.method)};
    frames = std::make_unique<render::PerformanceFrames>(p->score, p->plan, p->board, p->motion.get(), p->performance.events,
                                                         hud, outcomes, p->motion_options);
    window = open_window(frames->scene(), "guitarist: " + hud.piece);
  }
  render::FrameInput frame_in;
#else
  if (!o.no_window) std::cerr << "guitarist: no window in this build; playing without one (--no-window)\n";
#endif
  const double end_s = std::max(p->score.length_s, p->performance.events.empty() ? 0.0 : p->performance.events.back().time_s) + 1.5;
  perform::Transport transport(p->performance.events, end_s);
  const double lead_s = out->latency_s() + 0.010;  // schedule this far ahead of the audio clock
  transport.start(out->time_s() + lead_s);
  std::vector<SoundEvent> due;
  std::size_t dropped = 0;
  auto last_status = std::chrono::steady_clock::now();
  StreamWatch watch(*out);
  bool lost = false;
  while (!stop_requested() && !transport.finished(out->time_s())) {
    const double now = out->time_s();
    if ((lost = watch.lost())) break;
    switch (keys.poll()) {
      case Key::kSpace: transport.toggle_pause(now + lead_s, due); break;
      case Key::kLeft: transport.seek(now + lead_s, transport.piece_time(now) - 5.0, due); break;
      case Key::kRight: transport.seek(now + lead_s, transport.piece_time(now) + 5.0, due); break;
      case Key::kPlus: transport.set_tempo(now, transport.tempo() * 1.1); break;
      case Key::kMinus: transport.set_tempo(now, transport.tempo() / 1.1); break;
      case Key::kQuit: set_soft_stop(false), ::raise(SIGINT); break;
      case Key::kNone: break;
    }
#ifdef GTR_WITH_RENDER
    if (window) {
      if (window->paused() != transport.paused()) transport.toggle_pause(now + lead_s, due);
      if (window->should_close()) break;
      frames->frame(transport.piece_time(now), frame_in);
      window->draw(frame_in);
    }
    // A software-rendered frame can take longer than the audio lead: schedule further ahead then.
    const double horizon_s = window ? 0.500 : 0.030;
#else
    const double horizon_s = 0.030;
#endif
    transport.take_due(now + lead_s + horizon_s, due);
    for (const SoundEvent& e : due) dropped += !out->push(e);
    due.clear();
    if (!o.quiet && ::isatty(STDERR_FILENO) && std::chrono::steady_clock::now() - last_status > std::chrono::milliseconds(250)) {
      last_status = std::chrono::steady_clock::now();
      std::fprintf(stderr, "\r%7.2f / %.2f s  tempo x%.2f %s   ", transport.piece_time(now), end_s, transport.tempo(),
                   transport.paused() ? "(paused)" : "        ");
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  if (!lost) finish_stream(*out, out->time_s() + lead_s, 0.05);
  set_soft_stop(false);
  if (!o.quiet && ::isatty(STDERR_FILENO)) std::fputc('\n', stderr);
  if (lost) {
    char at[64];
    std::snprintf(at, sizeof at, " at %.2f s of the piece", transport.piece_time(out->time_s()));
    throw std::runtime_error(StreamWatch::message(*out) + at);
  }
  std::cerr << "guitarist: played " << p->score.notes.size() << " notes through " << out->api_name() << " ("
            << out->buffer_frames() << "-frame buffer); " << out->late_events() << " late events, " << dropped << " dropped"
            << (stop_requested() ? "; stopped" : "") << '\n';
}
#else
void run_play(const PlayOptions&) {
  throw InputError("this build has no audio output (GTR_WITH_AUDIO=OFF); use `guitarist render FILE -o out.wav`");
}
#endif

}  // namespace

void register_play_command(CLI::App& app) {
  auto o = std::make_shared<PlayOptions>();
  CLI::App* cmd = app.add_subcommand("play", "Play the piece in real time through the audio device");
  add_input_options(*cmd, o->input);
  add_guitar_options(*cmd, o->guitar);
  add_fingering_options(*cmd, o->fingering);
  add_performance_options(*cmd, o->performance);
  cmd->add_option("--audio-api", o->audio_api, "jack, pulse, alsa or dummy (default: the first that works)");
  cmd->add_option("--buffer", o->buffer, "Frames per audio buffer (default 256)")->check(CLI::Range(16u, 8192u));
  cmd->add_option("--device", o->device, "Output device: RtAudio id or a part of its name");
  cmd->add_option("--rate", o->rate, "Sample rate in Hz (default 48000)")->check(CLI::Range(8000.0, 192000.0));
  cmd->add_flag("--no-window", o->no_window, "Sound only, no window");
  cmd->add_flag("--quiet", o->quiet, "No progress line");
  cmd->callback([o] { run_play(*o); });
}

}  // namespace gtr::app
