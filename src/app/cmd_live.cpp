// `guitarist live`: play the guitarist from a MIDI keyboard in real time.
//
// Threads (only the app starts any):
//   - RtMidi's thread (JACK's process thread with --midi-api jack) copies each message into a
//     plain LiveMidiMessage and pushes it onto LiveMidiInput's lock-free queue; nothing else;
//   - the performer (the main thread without a window, a thread of its own with one) pops the
//     messages, hands each to perform::LivePerformer (it fingers the note, asks the live hands when
//     and what it sounds, keeps the ledger for --report), keeps the resulting SoundEvents in time
//     order and pushes each onto RealtimeOutput's queue shortly before it is due. It also renders
//     the recording (a second synth fed the same events, synth::WavRecorder) and watches the audio clock: a clock that
//     stops (the JACK server died) ends the performance. It runs SCHED_FIFO 10, below JACK's threads, when those are
//     real-time themselves (see make_performer_realtime);
//   - with a window, the main thread (GLFW's) draws it: the performer sends each note and each
//     sound event through a lock-free queue (LiveViewQueue) and never waits for the picture;
//   - RtAudio's callback only renders (stream_engine.h): no allocation, locks, prints or throws.
// Ctrl-C (SIGINT/SIGTERM) or closing the window is a soft stop: the loop ends, the strings are
// damped, the recording and the report are written whole (temporary name, then rename).
#include <pthread.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <exception>
#include <iostream>
#include <memory>
#include <thread>
#include <vector>

#include "commands.h"
#include "gtr/core/atomic_file.h"
#include "gtr/core/error.h"
#include "gtr/perform/live_performer.h"
#include "options.h"
#include "pipeline.h"
#include "signals.h"

#if defined(GTR_WITH_AUDIO) && defined(GTR_WITH_LIVE_MIDI)
#include "gtr/midi/live_input.h"
#include "gtr/synth/guitar_synth.h"
#include "gtr/synth/realtime_output.h"
#include "gtr/synth/wav_recorder.h"
#include "live_loop.h"
#include "live_view.h"
#include "realtime_common.h"
#endif
#if defined(GTR_WITH_RENDER) && defined(GTR_WITH_AUDIO) && defined(GTR_WITH_LIVE_MIDI)
#include "app_window.h"
#endif

namespace gtr::app {

namespace {

struct LiveOptions {
  std::string midi_api = "jack";
  bool list_ports = false;
  std::string port;  // empty: a virtual input port
  std::string audio_api = "jack";
  unsigned buffer = 128;
  std::string device;
  double rate = 48000.0;
  bool no_window = false;
  std::string camera = "closeup";
  std::string record;
  std::string report;
  double max_delay_ms = 50.0;
  double gather_ms = 0.0;
  std::size_t midi_queue = 4096;
  GuitarOptions guitar;
  std::string skill = "intermediate";
  std::optional<double> hand_size_mm;
  std::string strings = "nylon";
  std::string attack = "finger";
  bool quiet = false;
};

#if defined(GTR_WITH_AUDIO) && defined(GTR_WITH_LIVE_MIDI)

void list_ports(const LiveOptions& o) {
  midi::LiveMidiInput in(midi::parse_midi_api(o.midi_api), "guitarist");
  const auto names = in.port_names();
  std::cout << "MIDI input ports (" << o.midi_api << "): " << names.size() << '\n';
  for (std::size_t i = 0; i < names.size(); ++i) std::cout << "  " << i << ": " << names[i] << '\n';
}

// After the loop: the strings damped and the stream closed, the recording and the report written
// whole, the counts printed; a lost audio stream is an error naming what was kept.
void finish_live(LiveSession& session, const LiveOptions& o) {
  synth::RealtimeOutput& out = session.out;
  const double end_s = out.time_s();
  if (!session.audio_lost) {
    // Let the strings stop, then close the stream.
    finish_stream(out, std::max(end_s + session.buffer_s, session.last_pushed_s), 3 * session.buffer_s + 0.05,
                  [&](const SoundEvent& damp) {
                    if (session.recorder) session.recorder->add(damp);
                  });
  }
  set_soft_stop(false);
  const double stop_s = out.time_s();
  if (session.recorder) {
    session.recorder->advance_to(static_cast<std::uint64_t>(std::llround(stop_s * session.rate)));
    session.recorder->finish();
  }
  perform::LivePerformer& player = session.performer;
  if (!o.report.empty()) player.ledger().write(o.report, stop_s);
  const perform::Summary& counts = player.ledger().counts();
  char line[320];
  std::snprintf(
      line, sizeof line,
      "guitarist: live: %zu notes: %zu hit, %zu wrong, %zu late, %zu missed; MIDI %llu messages received, "
      "%llu dropped (queue full); %llu sound events, %llu late, %llu dropped; %llu notes transposed\n",
      counts.notes, counts.hits, counts.wrong, counts.late, counts.missed,
      static_cast<unsigned long long>(session.in.received()), static_cast<unsigned long long>(session.in.dropped()),
      static_cast<unsigned long long>(session.pushed), static_cast<unsigned long long>(out.late_events()),
      static_cast<unsigned long long>(session.dropped_events), static_cast<unsigned long long>(player.transposed()));
  std::cerr << line;
  if (session.recorder)
    std::cerr << "guitarist: live: recorded " << static_cast<double>(session.recorder->frames()) / session.rate
              << " s to " << o.record << '\n';
  if (session.audio_lost)
    throw std::runtime_error(StreamWatch::message(out) +
                             (o.record.empty() ? std::string() : "; the recording so far is kept in " + o.record));
}

void run_live(const LiveOptions& o) {
  if (o.list_ports) return list_ports(o);
  for (const std::string* out : {&o.record, &o.report})  // refuse an unwritable output before connecting
    if (!out->empty()) check_output_path(*out);
  const midi::MidiApi midi_api = midi::parse_midi_api(o.midi_api);
  const Fretboard board = make_fretboard(o.guitar);
  FingeringOptions fo;
  fo.skill = o.skill;
  fo.hand_size_mm = o.hand_size_mm;
  perform::LiveHandsOptions ho;
  ho.max_delay_s = o.max_delay_ms / 1000.0;
  ho.gather_s = std::min(o.gather_ms, o.max_delay_ms) / 1000.0;
  perform::LivePerformer player(board, make_handrix_options(fo), ho, o.guitar.out_of_range == OutOfRange::kTranspose,
                                !o.report.empty());
  PerformanceOptions po;
  po.strings = o.strings;
  po.attack = o.attack;
  const synth::SynthConfig config = make_synth_config(board, o.rate, po);
  // Audio first, so the JACK client "guitarist" is the one with the output ports (the MIDI client
  // gets the next free name JACK gives, guitarist-01).
  std::unique_ptr<synth::RealtimeOutput> out =
      open_output(config, o.audio_api, o.buffer, o.device, false,
                  o.audio_api == "jack" ? "; is a JACK server running (e.g. `jackd -d dummy`)?" : "");
  midi::LiveMidiInput in(midi_api, "guitarist", o.midi_queue);
  if (o.port.empty())
    in.open_virtual("midi_in");
  else
    in.open_port(o.port);
  std::unique_ptr<synth::WavRecorder> recorder;
  if (!o.record.empty()) recorder = std::make_unique<synth::WavRecorder>(o.record, config);
#if !defined(GTR_WITH_RENDER)
  if (!o.no_window) std::cerr << "guitarist: no window in this build; playing without one (--no-window)\n";
#endif

  ::signal(SIGPIPE, SIG_IGN);  // a dead JACK server must not kill us through its socket
  set_soft_stop(true);
  LiveSession session{o.quiet, player, *out, in, recorder.get()};
  session.rate = config.sample_rate;
  session.buffer_s = static_cast<double>(out->buffer_frames()) / session.rate;
  std::atomic<bool> quit{false};
  auto say_started = [&](const std::string& performer_priority) {
    std::cerr << "guitarist: live: MIDI in through " << o.midi_api
              << (o.port.empty() ? " (virtual port midi_in)" : " (port " + o.port + ")") << ", audio out through "
              << out->api_name() << " (" << out->buffer_frames() << "-frame buffer, " << session.rate
              << " Hz), max delay " << o.max_delay_ms << " ms, performer thread " << performer_priority
              << "; Ctrl-C stops" << std::endl;
  };
#if defined(GTR_WITH_RENDER)
  if (!o.no_window && has_display()) {
    perform_with_window(session, quit, board, o.skill, o.camera, say_started);
  } else
#endif
  {
    out->start();
    say_started(make_performer_realtime(::pthread_self()));
    perform_loop(session, quit, nullptr);
  }
  if (!o.quiet && ::isatty(STDERR_FILENO)) std::fputc('\n', stderr);
  finish_live(session, o);
}

#else

void run_live(const LiveOptions&) {
  throw InputError("this build has no live play (it needs GTR_WITH_AUDIO and GTR_WITH_LIVE_MIDI)");
}

#endif

}  // namespace

void register_live_command(CLI::App& app) {
  auto o = std::make_shared<LiveOptions>();
  CLI::App* cmd =
      app.add_subcommand("live", "Play from a MIDI keyboard in real time: the live fingering, the hands, the synth");
  cmd->add_option("--midi-api", o->midi_api, "MIDI input through jack (default) or alsa")
      ->check(CLI::IsMember({"jack", "alsa"}));
  cmd->add_flag("--list-ports", o->list_ports, "List the MIDI ports a keyboard can be connected from, and exit");
  cmd->add_option("--port", o->port,
                  "Connect to this MIDI output port (index or a part of its name); default: a virtual input port");
  cmd->add_option("--audio-api", o->audio_api, "jack (default), pulse, alsa or dummy");
  cmd->add_option("--buffer", o->buffer, "Frames per audio buffer (default 128; JACK uses its own period)")
      ->check(CLI::Range(16u, 8192u));
  cmd->add_option("--device", o->device, "Output device: RtAudio id or a part of its name");
  cmd->add_option("--rate", o->rate, "Sample rate in Hz (default 48000; must match the JACK server's)")
      ->check(CLI::Range(8000.0, 192000.0));
  cmd->add_flag("--no-window", o->no_window, "Sound only, no window");
  cmd->add_option("--camera", o->camera,
                  "The window's first camera: closeup (default), audience, player or side (keys 1-4 change it)")
      ->check(CLI::IsMember({"closeup", "audience", "player", "side"}));
  cmd->add_option("--record", o->record,
                  "Write what was played to this WAV file (kept whole however the performance ends)");
  cmd->add_option("--report", o->report, "Write asked against sounded, note by note, as JSON (the perform report)");
  cmd->add_option("--max-delay", o->max_delay_ms,
                  "Latest a note sounds after its key, in ms (default 50): a hand shift "
                  "that arrives later sounds what the finger is over then")
      ->check(CLI::Range(0.0, 10000.0));
  cmd->add_option("--gather", o->gather_ms,
                  "A key whose hand must move waits up to this many ms for the rest of its chord, "
                  "so the chord gets one shape (default 0; part of its delay, at most --max-delay)")
      ->check(CLI::Range(0.0, 25.0));
  cmd->add_option("--midi-queue", o->midi_queue, "Capacity of the MIDI queue, in messages (default 4096)")
      ->check(CLI::Range(16, 1 << 20));
  add_guitar_options(*cmd, o->guitar);
  cmd->add_option("--skill", o->skill, "novice, intermediate (default) or expert")
      ->check(CLI::IsMember({"novice", "intermediate", "expert"}));
  cmd->add_option("--hand-size", o->hand_size_mm, "Hand length in mm, wrist crease to middle fingertip")
      ->check(CLI::Range(120.0, 260.0));
  cmd->add_option("--strings", o->strings, "String set: nylon (default) or steel")
      ->check(CLI::IsMember({"nylon", "steel"}));
  cmd->add_option("--attack", o->attack, "Right hand: finger (default) or nail")
      ->check(CLI::IsMember({"finger", "nail"}));
  cmd->add_flag("--quiet", o->quiet, "No status line");
  cmd->callback([o] { run_live(*o); });
}

}  // namespace gtr::app
