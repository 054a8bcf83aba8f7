// `guitarist live`: play the guitarist from a MIDI keyboard in real time.
//
// Threads (only the app starts any):
//   - RtMidi's thread (JACK's process thread with --midi-api jack) copies each message into a
//     plain LiveMidiMessage and pushes it onto LiveMidiInput's lock-free queue; nothing else;
//   - the performer (the main thread without a window, a thread of its own with one) pops the
//     messages, fingers each note (LiveFingerer), asks the live hands when and what it sounds
//     (perform::LiveHands), keeps the resulting SoundEvents in time order and pushes each onto
//     RealtimeOutput's queue shortly before it is due. It also renders the recording (a second
//     synth fed the same events, see Recorder) and watches the audio clock: a clock that stops (the
//     JACK server died) ends the performance. It runs SCHED_FIFO 10, below JACK's threads, when those
//     are real-time themselves (see make_performer_realtime);
//   - with a window, the main thread (GLFW's) draws it: the performer sends each note and each
//     sound event through a lock-free queue (LiveViewQueue) and never waits for the picture;
//   - RtAudio's callback only renders (stream_engine.h): no allocation, locks, prints or throws.
// Ctrl-C (SIGINT/SIGTERM) or closing the window is a soft stop: the loop ends, the strings are
// damped, the recording and the report are written whole (temporary name, then rename).
#include <pthread.h>
#include <sched.h>
#include <sndfile.h>
#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <iostream>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <memory>
#include <thread>
#include <vector>

#include "commands.h"
#include "gtr/core/atomic_file.h"
#include "gtr/core/error.h"
#include "gtr/fingering/handrix.h"
#include "gtr/perform/live_hands.h"
#include "gtr/perform/report.h"
#include "options.h"
#include "pipeline.h"
#include "signals.h"

#if defined(GTR_WITH_AUDIO) && defined(GTR_WITH_LIVE_MIDI)
#include "gtr/midi/live_input.h"
#include "gtr/synth/guitar_synth.h"
#include "gtr/synth/realtime_output.h"
#include "live_view.h"
#include "realtime_common.h"
#endif
#if defined(GTR_WITH_RENDER) && defined(GTR_WITH_AUDIO) && defined(GTR_WITH_LIVE_MIDI)
#include "gtr/render/camera.h"
#include "gtr/render/window.h"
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
  std::size_t midi_queue = 4096;
  GuitarOptions guitar;
  std::string skill = "intermediate";
  std::optional<double> hand_size_mm;
  std::string strings = "nylon";
  std::string attack = "finger";
  bool quiet = false;
};

#if defined(GTR_WITH_AUDIO) && defined(GTR_WITH_LIVE_MIDI)

double steady_s() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

// What was played, as a WAV file: the same synth fed the same events as the stream (GuitarSynth is
// deterministic, so the samples are those the stream rendered; an event that raced the audio
// callback sounds up to one buffer later in the stream than in the file). Rendered on the performer
// thread up to the stream's clock and written as it goes, to a temporary name with the header kept
// valid, so whatever ends the performance (Ctrl-C, a dead JACK server) leaves the recording so far;
// finish() renames it into place.
class Recorder {
 public:
  Recorder(const std::string& path, const synth::SynthConfig& config)
      : path_(path), temp_(temporary_name_for(path)), synth_(config), block_(1024) {
    SF_INFO info{};
    info.samplerate = static_cast<int>(config.sample_rate);
    info.channels = 1;
    info.format = SF_FORMAT_WAV | SF_FORMAT_PCM_24;
    register_temporary(temp_);
    file_ = sf_open(temp_.c_str(), SFM_WRITE, &info);
    if (!file_) {
      unregister_temporary(temp_);
      throw InputError(path + ": cannot write the recording (" + sf_strerror(nullptr) + ")");
    }
    sf_command(file_, SFC_SET_UPDATE_HEADER_AUTO, nullptr, SF_TRUE);
    sf_command(file_, SFC_SET_CLIPPING, nullptr, SF_TRUE);
  }
  ~Recorder() {
    if (file_) {
      sf_close(file_);
      std::remove(temp_.c_str());
      unregister_temporary(temp_);
    }
  }
  void add(const SoundEvent& e) { pending_.push_back(e); }
  // Renders and writes up to `frame` of the stream clock.
  void advance_to(std::uint64_t frame) {
    while (synth_.frame() < frame) {
      const std::size_t n = static_cast<std::size_t>(std::min<std::uint64_t>(block_.size(), frame - synth_.frame()));
      const std::size_t used = synth_.render(block_.data(), n, pending_);
      pending_.erase(pending_.begin(), pending_.begin() + static_cast<std::ptrdiff_t>(used));
      if (sf_writef_float(file_, block_.data(), static_cast<sf_count_t>(n)) != static_cast<sf_count_t>(n))
        throw InputError(path_ + ": writing the recording failed (" + sf_strerror(file_) + ")");
      frames_ += n;
    }
  }
  void finish() {
    if (sf_close(file_) != 0) throw InputError(path_ + ": closing the recording failed");
    file_ = nullptr;
    if (std::rename(temp_.c_str(), path_.c_str()) != 0) {
      std::remove(temp_.c_str());
      unregister_temporary(temp_);
      throw InputError(path_ + ": cannot rename the recording into place");
    }
    unregister_temporary(temp_);
  }
  std::uint64_t frames() const { return frames_; }

 private:
  std::string path_, temp_;
  synth::GuitarSynth synth_;
  std::vector<float> block_;
  std::vector<SoundEvent> pending_;  // handed to the stream, not yet rendered here
  SNDFILE* file_ = nullptr;
  std::uint64_t frames_ = 0;
};

// Asked against sounded, for --report: kept only when a report is asked for (memory stays flat
// otherwise), in the perform report's format.
struct Ledger {
  bool keep = false;
  Score score;
  fingering::Plan plan;
  perform::Performance performance;
  std::array<int, 128> open_note{};  // index+1 of the sounding note of each pitch, 0 none
  perform::Summary counts;           // kept always: notes, hits, wrong, missed, late

  void add(const perform::LiveNote& n) {
    ++counts.notes;
    counts.hits += n.status == perform::NoteStatus::kHit;
    counts.wrong += n.status == perform::NoteStatus::kWrong;
    counts.missed += n.status == perform::NoteStatus::kMissed;
    counts.late += n.status == perform::NoteStatus::kLate;
    if (!keep) return;
    score.notes.push_back(perform::score_note(n, n.asked_s));
    plan.notes.push_back(n.fingering);
    perform::NoteOutcome o;
    o.status = n.status;
    o.cause = n.cause;
    o.fingertip_error_mm = n.fingertip_error_mm;
    if (n.status != perform::NoteStatus::kMissed) {
      o.sounded_pitch = n.sounded_pitch;
      o.sounded_onset_s = n.sounded_s;
    }
    performance.notes.push_back(o);
    if (n.pitch >= 0 && n.pitch < 128) open_note[static_cast<std::size_t>(n.pitch)] = static_cast<int>(score.notes.size());
  }
  void note_off(int pitch, double t_s) {
    if (!keep || pitch < 0 || pitch >= 128) return;
    int& k = open_note[static_cast<std::size_t>(pitch)];
    if (k > 0) score.notes[static_cast<std::size_t>(k - 1)].duration_s = std::max(0.0, t_s - score.notes[static_cast<std::size_t>(k - 1)].onset_s);
    k = 0;
  }
  void sounded(const SoundEvent& e) {
    if (keep) performance.events.push_back(e);
  }
  void write(const std::string& path, double end_s) {
    for (std::size_t p = 0; p < open_note.size(); ++p)
      if (open_note[p] > 0) note_off(static_cast<int>(p), end_s);
    update_length(score);
    score.title = "live";
    plan.method = fingering::Method::kLive;
    std::vector<SoundEvent> ev = performance.events;
    std::stable_sort(ev.begin(), ev.end(), [](const SoundEvent& a, const SoundEvent& b) { return a.time_s < b.time_s; });
    performance.summary = perform::score_events(score, ev, 0.05);
    performance.summary.hits = counts.hits;
    performance.summary.wrong = counts.wrong;
    performance.summary.missed = counts.missed;
    performance.summary.late = counts.late;
    write_file_atomically(path, perform::report_json(score, plan, performance));
  }
};

void list_ports(const LiveOptions& o) {
  midi::LiveMidiInput in(midi::parse_midi_api(o.midi_api), "guitarist");
  const auto names = in.port_names();
  std::cout << "MIDI input ports (" << o.midi_api << "): " << names.size() << '\n';
  for (std::size_t i = 0; i < names.size(); ++i) std::cout << "  " << i << ": " << names[i] << '\n';
}

// What the performer loop works with: set up on the main thread before it starts, read back after.
struct Session {
  const LiveOptions& o;
  const Fretboard& board;
  fingering::LiveFingerer& fingerer;
  perform::LiveHands& hands;
  synth::RealtimeOutput& out;
  midi::LiveMidiInput& in;
  Recorder* recorder;  // null without --record
  Ledger& ledger;
  double rate = 48000.0;
  double buffer_s = 0.0;
  // Results:
  double last_pushed_s = 0.0;
  std::uint64_t pushed = 0, dropped_events = 0, transposed = 0, view_dropped = 0;
  bool audio_lost = false;
};

// The performer: MIDI in, the fingering and the hands, events out, until `quit` or a signal. With a
// `view`, every note and every event handed to the stream is also sent to the window (never waited
// for: a full queue only costs the picture a note).
void perform_loop(Session& s, const std::atomic<bool>& quit, LiveViewQueue* view) {
  const LiveOptions& o = s.o;
  synth::RealtimeOutput& out = s.out;
  const bool transpose = o.guitar.out_of_range == OutOfRange::kTranspose;
  // Events decided but not yet handed to the stream, sorted by time (a delayed pluck may come
  // after the immediate events of later notes).
  std::vector<SoundEvent> pending;
  pending.reserve(1024);
  double last_asked_s = 0.0;
  std::array<int, 128> sounding_pitch{};  // fingerer pitch per key (after transposing), -1 none
  sounding_pitch.fill(-1);
  perform::LiveNote note;
  perform::LiveEvents events;
  LiveViewItem item;

  auto add_events = [&](const perform::LiveEvents& ev) {
    for (int i = 0; i < ev.count; ++i) {
      const SoundEvent& e = ev.items[static_cast<std::size_t>(i)];
      pending.insert(std::upper_bound(pending.begin(), pending.end(), e,
                                      [](const SoundEvent& a, const SoundEvent& b) { return a.time_s < b.time_s; }),
                     e);
    }
  };

  StreamWatch watch(out);
  // The clock pair of the previous pass (wall, stream), for the messages' stream times.
  double prev_wall = steady_s(), prev_now = out.time_s();
  auto last_status = std::chrono::steady_clock::now();
  while (!stop_requested() && !quit.load(std::memory_order_relaxed)) {
    const double wall = steady_s();
    const double now = out.time_s();
    if (watch.lost()) {
      s.audio_lost = true;
      break;
    }
    midi::LiveMidiMessage m;
    while (s.in.pop(m)) {
      // The message's time on the stream clock, never later than the stream's clock when it
      // arrived: the stream clock read on the previous pass, before the message came (the pass
      // before popped everything that had come by then), or earlier by the wall time between. Not
      // "now less the wall time it waited": a dummy or overloaded server runs its cycles unevenly
      // (a stall, then a burst), so the stream can advance faster than the wall clock, and that
      // estimate would put a note late — and a delayed pluck past --max-delay.
      const double t = std::max(last_asked_s, std::min(now, prev_now - std::max(0.0, prev_wall - m.arrival_s)));
      last_asked_s = t;
      events.count = 0;
      const int type = m.status & 0xF0;
      if (type == 0x90 && m.data2 > 0) {
        int pitch = m.data1 & 0x7F;
        if (transpose && pitch < 128) {
          const int p0 = pitch;
          while (pitch < s.board.lowest_pitch()) pitch += 12;
          while (pitch > s.board.highest_pitch()) pitch -= 12;
          s.transposed += pitch != p0;
        }
        const fingering::NoteFingering f = s.fingerer.on_note(pitch, t, m.data2);
        sounding_pitch[m.data1 & 0x7F] = pitch;
        s.hands.on_note(pitch, m.data2, f, t, note, events);
        s.ledger.add(note);
        if (view) {
          item.is_note = true;
          item.note = note;
          s.view_dropped += !view->push(item);
        }
      } else if (type == 0x80 || type == 0x90) {
        const int pitch = sounding_pitch[m.data1 & 0x7F];
        if (pitch >= 0) {
          s.fingerer.on_note_off(pitch, t);
          s.hands.on_note_off(pitch, t, events);
          s.ledger.note_off(pitch, t);
          sounding_pitch[m.data1 & 0x7F] = -1;
        }
      } else if (type == 0xB0 && m.data1 == 64) {
        s.hands.on_sustain(m.data2 >= 64, t, events);
      } else if (type == 0xB0 && (m.data1 == 123 || m.data1 == 120)) {
        s.hands.all_notes_off(t, events);
        for (int k = 0; k < 128; ++k)
          if (sounding_pitch[static_cast<std::size_t>(k)] >= 0) {
            s.fingerer.on_note_off(sounding_pitch[static_cast<std::size_t>(k)], t);
            s.ledger.note_off(sounding_pitch[static_cast<std::size_t>(k)], t);
            sounding_pitch[static_cast<std::size_t>(k)] = -1;
          }
      }
      add_events(events);
    }
    // Hand over what is due before the end of the next buffer and 3 ms more, never earlier than
    // the stream's clock (that would be late) nor than the last event handed over (the stream
    // needs order). The 3 ms let a delayed pluck reach the stream in time when this thread wakes
    // late (a loaded machine, no real-time priority); the price: a key struck within that window
    // before a delayed pluck is due sounds with it, up to a buffer and 3 ms late.
    const double horizon = out.time_s() + s.buffer_s + 0.003;
    std::size_t n = 0;
    while (n < pending.size() && pending[n].time_s <= horizon) {
      SoundEvent e = pending[n++];
      e.time_s = std::max({e.time_s, out.time_s(), s.last_pushed_s});
      if (out.push(e)) {
        s.last_pushed_s = e.time_s;
        ++s.pushed;
        if (s.recorder) s.recorder->add(e);
        s.ledger.sounded(e);
        if (view) {
          item.is_note = false;
          item.sound = e;
          s.view_dropped += !view->push(item);
        }
      } else {
        ++s.dropped_events;
      }
    }
    pending.erase(pending.begin(), pending.begin() + static_cast<std::ptrdiff_t>(n));
    if (s.recorder) s.recorder->advance_to(static_cast<std::uint64_t>(std::llround(out.time_s() * s.rate)));
    if (!o.quiet && ::isatty(STDERR_FILENO) && std::chrono::steady_clock::now() - last_status > std::chrono::milliseconds(250)) {
      last_status = std::chrono::steady_clock::now();
      std::fprintf(stderr, "\r%8.1f s  %zu notes, %zu wrong  hand at fret %d%s   ", now, s.ledger.counts.notes,
                   s.ledger.counts.wrong, std::max(s.hands.hand_position(), 0), s.hands.sustain() ? "  (pedal)" : "");
    }
    prev_wall = wall;
    prev_now = now;
    // Short naps: a note-on must reach the stream before the next buffer starts.
    std::this_thread::sleep_for(std::chrono::microseconds(200));
  }
}

// Whether any other thread of this process runs real-time (SCHED_FIFO/SCHED_RR) above `priority`:
// the audio threads do when the audio system schedules them so (a JACK server started with -R, the
// default of jackd; RtAudio's ALSA/Pulse thread with RTAUDIO_SCHEDULE_REALTIME and the permission).
// Read from /proc/self/task/*/stat (fields 40 rt_priority and 41 policy, proc(5)).
bool other_threads_realtime_above(int priority) {
  const long self = ::syscall(SYS_gettid);
  std::error_code ec;
  for (const auto& task : std::filesystem::directory_iterator("/proc/self/task", ec)) {
    if (task.path().filename().string() == std::to_string(self)) continue;
    std::ifstream in(task.path() / "stat");
    std::string stat((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const std::size_t close = stat.rfind(')');
    if (close == std::string::npos) continue;
    std::istringstream fields(stat.substr(close + 1));
    std::string f;
    long rt_priority = 0, policy = 0;
    for (int n = 3; n <= 41 && fields >> f; ++n) {
      if (n == 40) rt_priority = std::atol(f.c_str());
      if (n == 41) policy = std::atol(f.c_str());
    }
    if ((policy == SCHED_FIFO || policy == SCHED_RR) && rt_priority > priority) return true;
  }
  return false;
}

// The performer is soft real time: a note-on must be handed to the stream before the next audio
// buffer starts. It asks for a low real-time priority (SCHED_FIFO 10, below JACK's, which defaults
// to 70 and up), but only when the audio threads are real-time themselves: above audio threads at
// normal priority (a JACK server with --no-realtime) a busy performer (a flood of MIDI) would take
// the CPU from them and cause the xruns it must never cause. Called after the stream started (the
// audio threads exist then). Returns how it runs, for the start line.
std::string make_performer_realtime(pthread_t thread) {
  constexpr int kPriority = 10;
  if (!other_threads_realtime_above(kPriority))
    return "at normal priority (the audio threads are not real-time, so neither is it)";
  sched_param sp{};
  sp.sched_priority = kPriority;
  if (::pthread_setschedparam(thread, SCHED_FIFO, &sp) != 0) return "at normal priority (no real-time permission)";
  return "real-time (SCHED_FIFO 10)";
}

#if defined(GTR_WITH_RENDER)
bool has_display() {
  if (std::getenv("DISPLAY") || std::getenv("WAYLAND_DISPLAY")) return true;
  std::cerr << "guitarist: no display; playing without a window (--no-window)\n";
  return false;
}

// Linux: nice applies per thread (setpriority on a thread id), and threads started from this one
// inherit it. Best effort: a refusal leaves the priority as it was.
void lower_this_threads_priority() {
  ::setpriority(PRIO_PROCESS, static_cast<id_t>(::syscall(SYS_gettid)), 10);
}

// The window; null (and said why) when it does not open.
std::unique_ptr<render::Window> open_live_window(const LiveOptions& o, const LiveView& view) {
  auto window = std::make_unique<render::Window>(view.scene());
  try {
    window->open(1280, 720, "guitarist: live");
  } catch (const std::exception& e) {
    std::cerr << "guitarist: no window (" << e.what() << "); playing without one\n";
    return nullptr;
  }
  if (const auto preset = render::parse_camera_preset(o.camera)) window->set_preset(*preset);
  return window;
}
#endif

void run_live(const LiveOptions& o) {
  if (o.list_ports) return list_ports(o);
  for (const std::string* out : {&o.record, &o.report})  // refuse an unwritable output before connecting
    if (!out->empty()) check_output_path(*out);
  const midi::MidiApi midi_api = midi::parse_midi_api(o.midi_api);
  const Fretboard board = make_fretboard(o.guitar);
  FingeringOptions fo;
  fo.skill = o.skill;
  fo.hand_size_mm = o.hand_size_mm;
  fingering::LiveFingerer fingerer(board, make_handrix_options(fo));
  perform::LiveHandsOptions ho;
  ho.max_delay_s = o.max_delay_ms / 1000.0;
  perform::LiveHands hands(board, ho);

  PerformanceOptions po;
  po.strings = o.strings;
  po.attack = o.attack;
  const synth::SynthConfig config = make_synth_config(board, o.rate, po);
  synth::AudioOutputOptions ao;
  ao.api = o.audio_api;
  ao.buffer_frames = o.buffer;
  ao.stream_name = "guitarist";
  set_output_device(o.device, ao);

  // Audio first, so the JACK client "guitarist" is the one with the output ports; the MIDI
  // client gets the next free name JACK gives (guitarist-01).
  std::unique_ptr<synth::RealtimeOutput> out;
  try {
    out = std::make_unique<synth::RealtimeOutput>(config, ao);
  } catch (const InputError&) {
    throw;
  } catch (const std::exception& e) {
    throw InputError(std::string("no audio output (") + e.what() + ")" +
                     (o.audio_api == "jack" ? "; is a JACK server running (e.g. `jackd -d dummy`)?" : ""));
  }
  midi::LiveMidiInput in(midi_api, "guitarist", o.midi_queue);
  if (o.port.empty())
    in.open_virtual("midi_in");
  else
    in.open_port(o.port);

  std::unique_ptr<Recorder> recorder;
  if (!o.record.empty()) recorder = std::make_unique<Recorder>(o.record, config);
  Ledger ledger;
  ledger.keep = !o.report.empty();

#if !defined(GTR_WITH_RENDER)
  if (!o.no_window) std::cerr << "guitarist: no window in this build; playing without one (--no-window)\n";
#endif

  ::signal(SIGPIPE, SIG_IGN);  // a dead JACK server must not kill us through its socket
  set_soft_stop(true);
  Session session{o, board, fingerer, hands, *out, in, recorder.get(), ledger};
  session.rate = config.sample_rate;
  session.buffer_s = static_cast<double>(out->buffer_frames()) / session.rate;
  const double rate = session.rate;
  std::atomic<bool> quit{false};
  auto say_started = [&](const std::string& performer_priority) {
    std::cerr << "guitarist: live: MIDI in through " << o.midi_api
              << (o.port.empty() ? " (virtual port midi_in)" : " (port " + o.port + ")") << ", audio out through "
              << out->api_name() << " (" << out->buffer_frames() << "-frame buffer, " << rate << " Hz), max delay "
              << o.max_delay_ms << " ms, performer thread " << performer_priority << "; Ctrl-C stops" << std::endl;
  };
#if defined(GTR_WITH_RENDER)
  if (!o.no_window && has_display()) {
    // The performer on its own thread, the window on this one (GLFW wants the main thread). The
    // performer is started first and waits at a gate: this thread then lowers its own priority
    // (nice 10) before it creates the GL context, so the picture, and the rasterizer threads a
    // software GL driver (llvmpipe) starts from this thread, never take the CPU from what makes
    // the sound (the JACK server, its clients, the performer), which keep theirs.
    LiveViewQueue queue(4096);
    std::exception_ptr failed;
    std::atomic<bool> done{false};
    std::atomic<int> gate{0};  // 0: wait; 1: go, with the window; 2: go, without one
    std::thread performer([&] {
      while (gate.load() == 0) std::this_thread::sleep_for(std::chrono::milliseconds(1));
      try {
        perform_loop(session, quit, gate.load() == 1 ? &queue : nullptr);
      } catch (...) {
        failed = std::current_exception();
      }
      done.store(true);
    });
    std::string performer_priority;
    std::unique_ptr<LiveView> view;
    std::unique_ptr<render::Window> window;
    try {
      out->start();  // before the nice: JACK's client thread starts here and inherits this thread's
      performer_priority = make_performer_realtime(performer.native_handle());
      lower_this_threads_priority();
      view = std::make_unique<LiveView>(board, o.skill);
      window = open_live_window(o, *view);
    } catch (...) {
      quit.store(true);
      gate.store(2);
      performer.join();
      throw;
    }
    say_started(performer_priority);
    gate.store(window ? 1 : 2);
    if (window) {
      std::cerr << "guitarist: live: window open (keys 1-4 camera, Esc closes)" << std::endl;
      render::FrameInput frame_in;
      auto next_frame = std::chrono::steady_clock::now();
      while (!stop_requested() && !done.load()) {
        view->frame(queue, out->time_s(), frame_in);
        if (!window->draw(frame_in) || window->should_close()) break;
        // About 60 frames a second at most.
        next_frame += std::chrono::microseconds(16667);
        const auto now = std::chrono::steady_clock::now();
        if (next_frame > now)
          std::this_thread::sleep_until(next_frame);
        else
          next_frame = now;
      }
      quit.store(true);
    }
    performer.join();
    window.reset();
    if (failed) std::rethrow_exception(failed);
  } else
#endif
  {
    out->start();
    say_started(make_performer_realtime(::pthread_self()));
    perform_loop(session, quit, nullptr);
  }
  if (!o.quiet && ::isatty(STDERR_FILENO)) std::fputc('\n', stderr);
  const double end_s = out->time_s();
  if (!session.audio_lost) {
    // Let the strings stop, then close the stream.
    finish_stream(*out, std::max(end_s + session.buffer_s, session.last_pushed_s), 3 * session.buffer_s + 0.05,
                  [&](const SoundEvent& damp) {
                    if (recorder) recorder->add(damp);
                  });
  }
  set_soft_stop(false);
  const double stop_s = out->time_s();
  if (recorder) {
    recorder->advance_to(static_cast<std::uint64_t>(std::llround(stop_s * rate)));
    recorder->finish();
  }
  if (!o.report.empty()) ledger.write(o.report, stop_s);
  char line[320];
  std::snprintf(line, sizeof line,
                "guitarist: live: %zu notes: %zu hit, %zu wrong, %zu late, %zu missed; MIDI %llu messages received, "
                "%llu dropped (queue full); %llu sound events, %llu late, %llu dropped; %llu notes transposed\n",
                ledger.counts.notes, ledger.counts.hits, ledger.counts.wrong, ledger.counts.late, ledger.counts.missed,
                static_cast<unsigned long long>(in.received()), static_cast<unsigned long long>(in.dropped()),
                static_cast<unsigned long long>(session.pushed), static_cast<unsigned long long>(out->late_events()),
                static_cast<unsigned long long>(session.dropped_events), static_cast<unsigned long long>(session.transposed));
  std::cerr << line;
  if (recorder)
    std::cerr << "guitarist: live: recorded " << static_cast<double>(recorder->frames()) / rate << " s to " << o.record << '\n';
  if (session.audio_lost)
    throw std::runtime_error(StreamWatch::message(*out) +
                             (o.record.empty() ? std::string() : "; the recording so far is kept in " + o.record));
}

#else

void run_live(const LiveOptions&) {
  throw InputError("this build has no live play (it needs GTR_WITH_AUDIO and GTR_WITH_LIVE_MIDI)");
}

#endif

}  // namespace

void register_live_command(CLI::App& app) {
  auto o = std::make_shared<LiveOptions>();
  CLI::App* cmd = app.add_subcommand("live", "Play from a MIDI keyboard in real time: the live fingering, the hands, the synth");
  cmd->add_option("--midi-api", o->midi_api, "MIDI input through jack (default) or alsa")->check(CLI::IsMember({"jack", "alsa"}));
  cmd->add_flag("--list-ports", o->list_ports, "List the MIDI ports a keyboard can be connected from, and exit");
  cmd->add_option("--port", o->port, "Connect to this MIDI output port (index or a part of its name); default: a virtual input port");
  cmd->add_option("--audio-api", o->audio_api, "jack (default), pulse, alsa or dummy");
  cmd->add_option("--buffer", o->buffer, "Frames per audio buffer (default 128; JACK uses its own period)")->check(CLI::Range(16u, 8192u));
  cmd->add_option("--device", o->device, "Output device: RtAudio id or a part of its name");
  cmd->add_option("--rate", o->rate, "Sample rate in Hz (default 48000; must match the JACK server's)")->check(CLI::Range(8000.0, 192000.0));
  cmd->add_flag("--no-window", o->no_window, "Sound only, no window");
  cmd->add_option("--camera", o->camera, "The window's first camera: closeup (default), audience, player or side (keys 1-4 change it)")
      ->check(CLI::IsMember({"closeup", "audience", "player", "side"}));
  cmd->add_option("--record", o->record, "Write what was played to this WAV file (kept whole however the performance ends)");
  cmd->add_option("--report", o->report, "Write asked against sounded, note by note, as JSON (the perform report)");
  cmd->add_option("--max-delay", o->max_delay_ms, "Latest a note sounds after its key, in ms (default 50): a hand shift "
                                                 "that arrives later sounds what the finger is over then")
      ->check(CLI::Range(0.0, 10000.0));
  cmd->add_option("--midi-queue", o->midi_queue, "Capacity of the MIDI queue, in messages (default 4096)")->check(CLI::Range(16, 1 << 20));
  add_guitar_options(*cmd, o->guitar);
  cmd->add_option("--skill", o->skill, "novice, intermediate (default) or expert")
      ->check(CLI::IsMember({"novice", "intermediate", "expert"}));
  cmd->add_option("--hand-size", o->hand_size_mm, "Hand length in mm, wrist crease to middle fingertip")->check(CLI::Range(120.0, 260.0));
  cmd->add_option("--strings", o->strings, "String set: nylon (default) or steel")->check(CLI::IsMember({"nylon", "steel"}));
  cmd->add_option("--attack", o->attack, "Right hand: finger (default) or nail")->check(CLI::IsMember({"finger", "nail"}));
  cmd->add_flag("--quiet", o->quiet, "No status line");
  cmd->callback([o] { run_live(*o); });
}

}  // namespace gtr::app
