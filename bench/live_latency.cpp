// live_latency: MIDI in to sound out of `guitarist live`, side by side with FluidSynth, on a private
// dummy-driver JACK server at each period asked for; then a MIDI flood into `guitarist live`.
//
// A program, not a test (the figures depend on the machine). Measured sample-accurately by one
// JACK client of this program: in its process callback it writes a note-on at a known frame offset
// of the cycle (jack_midi_event_write), and scans its audio input for the first sample whose
// magnitude exceeds the threshold; latency = (frame of that sample) - (frame of the note-on), both on
// JACK's frame clock. Offsets are drawn uniformly over the period (a keyboard's events land
// anywhere in a cycle). Between notes the output must have been silent for 50 ms.
//
// Flood: 5,000 MIDI events a second (note-on/note-off pairs over the guitar's range, spread over
// each cycle) for 10 s: xruns seen by the JACK server's clients during the flood against the same
// time idle and against FluidSynth idle and flooded the same way, the command's resident memory before and after, and
// its own count of MIDI messages received and dropped against the count sent.
//
//   live_latency [--notes N] [--periods 64,128] [--flood-seconds S] [--flood-rate R] [--no-fluidsynth] [--realtime]
#include <jack/jack.h>
#include <jack/midiport.h>

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <regex>
#include <string>
#include <vector>

#include "jack_server.h"
#include "live_rig.h"

namespace {

using namespace std::chrono_literals;

constexpr double kLoud = 0.01;      // first sample above -40 dBFS: "sound out"
constexpr double kQuiet = 0.001;    // silent below -60 dBFS
constexpr int kQuietFrames = 2400;  // 50 ms of silence between notes at 48 kHz

// The measuring client. All state touched by the process callback is plain atomics.
class Probe {
 public:
  enum State : int { kIdle, kArmed, kListening, kRelease, kFlood };

  Probe() {
    client_ = jack_client_open("gtr_latency_probe", JackNoStartServer, nullptr);
    if (!client_) return;
    midi_out_ = jack_port_register(client_, "midi_out", JACK_DEFAULT_MIDI_TYPE, JackPortIsOutput, 0);
    audio_in_ = jack_port_register(client_, "in", JACK_DEFAULT_AUDIO_TYPE, JackPortIsInput, 0);
    jack_set_process_callback(client_, &Probe::process, this);
    jack_set_xrun_callback(client_, &Probe::on_xrun, this);
    ok_ = midi_out_ && audio_in_ && jack_activate(client_) == 0;
  }
  ~Probe() {
    if (client_) jack_client_close(client_);
  }
  bool ok() const { return ok_; }
  jack_client_t* client() const { return client_; }
  unsigned period() const { return jack_get_buffer_size(client_); }
  double rate() const { return jack_get_sample_rate(client_); }

  bool connect(const std::string& midi_in, const std::string& audio_out) {
    for (int i = 0; i < 500; ++i) {
      const bool a = jack_connect(client_, jack_port_name(midi_out_), midi_in.c_str()) == 0 ||
                     jack_port_connected_to(midi_out_, midi_in.c_str());
      const bool b = jack_connect(client_, audio_out.c_str(), jack_port_name(audio_in_)) == 0 ||
                     jack_port_connected_to(audio_in_, audio_out.c_str());
      if (a && b) return true;
      std::this_thread::sleep_for(20ms);
    }
    return false;
  }
  void disconnect_all() { jack_port_disconnect(client_, midi_out_), jack_port_disconnect(client_, audio_in_); }

  // One note: returns the latency in frames, or -1 when nothing sounded within 1 s.
  long measure(int pitch, unsigned offset) {
    pitch_.store(pitch);
    offset_.store(offset % period());
    result_.store(-2);
    state_.store(kArmed);
    const auto until = std::chrono::steady_clock::now() + 3s;
    while (result_.load() == -2 && std::chrono::steady_clock::now() < until) std::this_thread::sleep_for(1ms);
    // Wait for the note-off to go out and the output to fall silent.
    const auto quiet_until = std::chrono::steady_clock::now() + 3s;
    while (state_.load() != kIdle && std::chrono::steady_clock::now() < quiet_until) std::this_thread::sleep_for(1ms);
    state_.store(kIdle);
    return result_.load() == -2 ? -1 : result_.load();
  }
  // Flood: `per_second` events, for `seconds`; returns events written.
  long flood(double per_second, double seconds) {
    flood_sent_.store(0);
    flood_per_frame_.store(per_second / rate());
    flood_frames_left_.store(static_cast<long>(seconds * rate()));
    state_.store(kFlood);
    while (state_.load() == kFlood) std::this_thread::sleep_for(10ms);
    return flood_sent_.load();
  }
  void wait_quiet() {
    const auto until = std::chrono::steady_clock::now() + 3s;
    quiet_run_.store(0);
    while (quiet_run_.load() < kQuietFrames && std::chrono::steady_clock::now() < until)
      std::this_thread::sleep_for(2ms);
  }
  long xruns() const { return xruns_.load(); }

 private:
  static int on_xrun(void* self) {
    static_cast<Probe*>(self)->xruns_.fetch_add(1);
    return 0;
  }
  static int process(jack_nframes_t n, void* self_v) {
    auto* self = static_cast<Probe*>(self_v);
    void* out = jack_port_get_buffer(self->midi_out_, n);
    jack_midi_clear_buffer(out);
    const auto* in = static_cast<const float*>(jack_port_get_buffer(self->audio_in_, n));
    const jack_nframes_t cycle = jack_last_frame_time(self->client_);
    // Silence tracking for the gaps between notes.
    long quiet = self->quiet_run_.load(std::memory_order_relaxed);
    for (jack_nframes_t i = 0; i < n; ++i) quiet = std::abs(in[i]) < kQuiet ? quiet + 1 : 0;
    self->quiet_run_.store(quiet, std::memory_order_relaxed);

    const int state = self->state_.load();
    if (state == kArmed && quiet >= kQuietFrames) {
      const jack_nframes_t k = self->offset_.load();
      unsigned char* ev = jack_midi_event_reserve(out, k, 3);
      if (ev) {
        ev[0] = 0x90, ev[1] = static_cast<unsigned char>(self->pitch_.load()), ev[2] = 100;
        self->sent_at_.store(static_cast<long>(cycle + k));
        self->state_.store(kListening);
      }
    } else if (state == kListening) {
      for (jack_nframes_t i = 0; i < n; ++i)
        if (std::abs(in[i]) > kLoud) {
          self->result_.store(static_cast<long>(cycle + i) - self->sent_at_.load());
          break;
        }
      const bool timed_out =
          static_cast<long>(cycle) - self->sent_at_.load() > static_cast<long>(jack_get_sample_rate(self->client_));
      if (self->result_.load() != -2 || timed_out) {
        unsigned char* ev = jack_midi_event_reserve(out, 0, 3);
        if (ev) ev[0] = 0x80, ev[1] = static_cast<unsigned char>(self->pitch_.load()), ev[2] = 0;
        self->quiet_run_.store(0);
        self->state_.store(kRelease);
      }
    } else if (state == kRelease && quiet >= kQuietFrames) {
      self->state_.store(kIdle);
    } else if (state == kFlood) {
      // Spread events evenly over the frames: note-on, note-off, next pitch.
      double due = self->flood_carry_ + self->flood_per_frame_.load() * n;
      const long count = static_cast<long>(due);
      self->flood_carry_ = due - static_cast<double>(count);
      for (long e = 0; e < count; ++e) {
        const jack_nframes_t at = static_cast<jack_nframes_t>((e * n) / std::max(1L, count));
        unsigned char* ev = jack_midi_event_reserve(out, at, 3);
        if (!ev) break;
        const long k = self->flood_sent_.load(std::memory_order_relaxed);
        const int pitch = 40 + static_cast<int>((k / 2) % 45);
        ev[0] = (k % 2 == 0) ? 0x90 : 0x80, ev[1] = static_cast<unsigned char>(pitch), ev[2] = (k % 2 == 0) ? 90 : 0;
        self->flood_sent_.store(k + 1, std::memory_order_relaxed);
      }
      if (self->flood_frames_left_.fetch_sub(n) <= static_cast<long>(n)) self->state_.store(kIdle);
    }
    return 0;
  }

  jack_client_t* client_ = nullptr;
  jack_port_t* midi_out_ = nullptr;
  jack_port_t* audio_in_ = nullptr;
  bool ok_ = false;
  std::atomic<int> state_{kIdle};
  std::atomic<int> pitch_{64};
  std::atomic<unsigned> offset_{0};
  std::atomic<long> sent_at_{0}, result_{-2}, quiet_run_{0}, xruns_{0};
  std::atomic<long> flood_sent_{0}, flood_frames_left_{0};
  std::atomic<double> flood_per_frame_{0.0};
  double flood_carry_ = 0.0;  // process thread only
};

std::vector<std::string> jack_ports(jack_client_t* c, const char* pattern, const char* type, unsigned long flags) {
  std::vector<std::string> out;
  const char** p = jack_get_ports(c, pattern, type, flags);
  for (int i = 0; p && p[i]; ++i) out.emplace_back(p[i]);
  if (p) jack_free(p);
  return out;
}

bool wait_ports(jack_client_t* c, const char* pattern, std::string& midi_in, std::string& audio_out) {
  for (int i = 0; i < 500; ++i) {
    auto m = jack_ports(c, pattern, JACK_DEFAULT_MIDI_TYPE, JackPortIsInput);
    auto a = jack_ports(c, pattern, JACK_DEFAULT_AUDIO_TYPE, JackPortIsOutput);
    if (!m.empty() && !a.empty()) {
      midi_in = m.front();
      audio_out = a.front();
      return true;
    }
    std::this_thread::sleep_for(20ms);
  }
  return false;
}

// test::JackServer, or with --realtime a server whose process threads run SCHED_FIFO (jackd -R),
// as a real audio setup has them: then the machine's other load cannot delay JACK's cycles.
class BenchJack {
 public:
  BenchJack(int period, bool realtime) {
    if (!realtime) {
      plain_ = std::make_unique<gtr::test::JackServer>(period);
      ok_ = plain_->ok();
      return;
    }
    name_ = "gtrbench" + std::to_string(::getpid()) + "_" + std::to_string(period);
    ::setenv("JACK_DEFAULT_SERVER", name_.c_str(), 1);
    ::setenv("JACK_NO_AUDIO_RESERVATION", "1", 1);
    const std::string p = std::to_string(period);
    const char* argv[] = {"jackd", "-R", "-P",    "70", "-n",      name_.c_str(), "-d",
                          "dummy", "-r", "48000", "-p", p.c_str(), nullptr};
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_addopen(&fa, 1, "/dev/null", O_WRONLY, 0);
    posix_spawn_file_actions_addopen(&fa, 2, "/dev/null", O_WRONLY, 0);
    ok_ = posix_spawnp(&pid_, "jackd", &fa, nullptr, const_cast<char**>(argv), environ) == 0;
    posix_spawn_file_actions_destroy(&fa);
    if (ok_) ok_ = std::system(("jack_wait -s " + name_ + " -w -t 10 >/dev/null 2>&1").c_str()) == 0;
  }
  ~BenchJack() {
    if (pid_ > 0) {
      ::kill(pid_, SIGTERM);
      ::waitpid(pid_, nullptr, 0);
    }
  }
  bool ok() const { return ok_; }

 private:
  std::unique_ptr<gtr::test::JackServer> plain_;
  std::string name_;
  pid_t pid_ = -1;
  bool ok_ = false;
};

struct Stats {
  std::size_t measured = 0, lost = 0;
  double median_ms = 0, p99_ms = 0, min_ms = 0, max_ms = 0;
};

Stats stats(std::vector<long> frames, std::size_t lost, double rate) {
  Stats s;
  s.lost = lost;
  s.measured = frames.size();
  if (frames.empty()) return s;
  std::sort(frames.begin(), frames.end());
  auto ms = [&](long f) { return 1000.0 * static_cast<double>(f) / rate; };
  s.median_ms = ms(frames[frames.size() / 2]);
  s.p99_ms =
      ms(frames[std::min(frames.size() - 1, static_cast<std::size_t>(0.99 * static_cast<double>(frames.size())))]);
  s.min_ms = ms(frames.front());
  s.max_ms = ms(frames.back());
  return s;
}

Stats run_notes(Probe& probe, int notes, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_int_distribution<unsigned> offset(0, probe.period() - 1);
  // First position: open strings and frets under the hand, no shift (the live fingering keeps
  // this melody in place; tests/live checks it), so the figure is the fast path.
  const int pitches[] = {60, 62, 64, 65, 67, 65, 64, 62, 60, 59, 57, 55};
  std::vector<long> frames;
  std::size_t lost = 0;
  probe.wait_quiet();
  for (int i = 0; i < notes; ++i) {
    const long f = probe.measure(pitches[i % 12], offset(rng));
    if (f < 0)
      ++lost;
    else
      frames.push_back(f);
  }
  return stats(frames, lost, probe.rate());
}

long rss_kb(pid_t pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/status");
  std::string line;
  while (std::getline(in, line))
    if (line.rfind("VmRSS:", 0) == 0) return std::atol(line.c_str() + 6);
  return -1;
}

void print(const char* who, unsigned period, const Stats& s) {
  std::printf("%-11s %6u  %5zu  %4zu   %7.3f  %7.3f  %7.3f  %7.3f\n", who, period, s.measured, s.lost, s.median_ms,
              s.p99_ms, s.min_ms, s.max_ms);
  std::fflush(stdout);
}

}  // namespace

int main(int argc, char** argv) {
  int notes = 150;
  std::vector<unsigned> periods{64, 128};
  double flood_s = 10.0, flood_rate = 5000.0;
  bool fluid = true, realtime = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--notes" && i + 1 < argc)
      notes = std::atoi(argv[++i]);
    else if (a == "--flood-seconds" && i + 1 < argc)
      flood_s = std::atof(argv[++i]);
    else if (a == "--flood-rate" && i + 1 < argc)
      flood_rate = std::atof(argv[++i]);
    else if (a == "--no-fluidsynth")
      fluid = false;
    else if (a == "--realtime")
      realtime = true;
    else if (a == "--periods" && i + 1 < argc) {
      periods.clear();
      std::string list = argv[++i];
      for (std::size_t p = 0; p < list.size();) {
        periods.push_back(static_cast<unsigned>(std::atoi(list.c_str() + p)));
        p = list.find(',', p);
        if (p == std::string::npos) break;
        ++p;
      }
    } else {
      std::fprintf(stderr,
                   "usage: live_latency [--notes N] [--periods 64,128] [--flood-seconds S] [--flood-rate R] "
                   "[--no-fluidsynth] [--realtime]\n");
      return 2;
    }
  }
  const char* sf2 = "/usr/share/sounds/sf2/FluidR3_GM.sf2";
  const std::string log_dir = std::filesystem::temp_directory_path().string();
  std::printf(
      "MIDI note-on to first sample above %.0f dBFS, dummy JACK driver at 48 kHz (%s), %d notes each, offsets uniform "
      "over the period\n",
      20.0 * std::log10(kLoud), realtime ? "jackd -R, SCHED_FIFO 70" : "jackd --no-realtime", notes);
  std::printf("%-11s %6s  %5s  %4s   %7s  %7s  %7s  %7s\n", "system", "period", "notes", "lost", "median", "p99", "min",
              "max");
  // FluidSynth as a JACK client with its own MIDI input, the peer (its shell on a port of its own).
  auto start_fluidsynth = [&](int tag) {
    const std::string shell_port = std::to_string(20000 + (::getpid() + tag) % 20000);
    return gtr::test::Child({"/usr/bin/fluidsynth", "-a", "jack", "-m", "jack", "-i", "-s", "-R", "0", "-C", "0", "-r",
                             "48000", "-o", "shell.port=" + shell_port, sf2},
                            log_dir + "/live_latency_fluidsynth.txt");
  };
  for (unsigned period : periods) {
    BenchJack jack(static_cast<int>(period), realtime);
    if (!jack.ok()) {
      std::fprintf(stderr, "live_latency: jackd -d dummy did not start\n");
      return 1;
    }
    Probe probe;
    if (!probe.ok()) return 1;
    {
      gtr::test::Child live({gtr::test::guitarist_binary(), "live", "--midi-api", "jack", "--audio-api", "jack",
                             "--no-window", "--buffer", std::to_string(period)},
                            log_dir + "/live_latency_guitarist.txt");
      std::string midi_in, audio_out;
      if (!wait_ports(probe.client(), "guitarist", midi_in, audio_out) || !probe.connect(midi_in, audio_out)) {
        std::fprintf(stderr, "live_latency: guitarist live did not come up: %s\n", live.stderr_text().c_str());
        return 1;
      }
      std::this_thread::sleep_for(300ms);
      print("guitarist", period, run_notes(probe, notes, 1 + period));
      probe.disconnect_all();
      live.signal(SIGINT);
      int status = 0;
      live.wait(5000ms, status);
      // Its own account: every note should be a hit sounded at once.
      const std::string err = live.stderr_text();
      std::smatch m;
      if (std::regex_search(err, m, std::regex(R"(live: (\d+ notes: [^;]*);)")))
        std::printf("            (guitarist: %s)\n", m[1].str().c_str());
    }
    if (fluid) {
      gtr::test::Child fs = start_fluidsynth(static_cast<int>(period));
      std::string midi_in, audio_out;
      if (!wait_ports(probe.client(), "fluidsynth", midi_in, audio_out) || !probe.connect(midi_in, audio_out)) {
        std::fprintf(stderr, "live_latency: fluidsynth did not come up: %s\n", fs.stderr_text().c_str());
        return 1;
      }
      std::this_thread::sleep_for(500ms);
      print("fluidsynth", period, run_notes(probe, notes, 1 + period));
      probe.disconnect_all();
      fs.signal(SIGTERM);
      int status = 0;
      fs.wait(5000ms, status);
    }
  }

  if (flood_s > 0) {
    BenchJack jack(64, realtime);
    Probe probe;
    if (!jack.ok() || !probe.ok()) return 1;
    // The server's own xrun rate here (no guitarist yet): the dummy driver without real-time
    // scheduling on a shared machine misses deadlines by itself.
    const long xb = probe.xruns();
    std::this_thread::sleep_for(std::chrono::duration<double>(flood_s));
    const long base_xruns = probe.xruns() - xb;
    // The peer: FluidSynth idle, then flooded the same way (does any client cost the server xruns?).
    long fluid_idle_xruns = -1, fluid_flood_xruns = -1;
    if (fluid) {
      gtr::test::Child fs = start_fluidsynth(1);
      std::string f_in, f_out;
      if (wait_ports(probe.client(), "fluidsynth", f_in, f_out) && probe.connect(f_in, f_out)) {
        std::this_thread::sleep_for(1s);
        const long f0 = probe.xruns();
        std::this_thread::sleep_for(std::chrono::duration<double>(flood_s));
        fluid_idle_xruns = probe.xruns() - f0;
        const long f1 = probe.xruns();
        probe.flood(flood_rate, flood_s);
        fluid_flood_xruns = probe.xruns() - f1;
        probe.disconnect_all();
      }
      fs.signal(SIGTERM);
      int fs_status = 0;
      fs.wait(5000ms, fs_status);
      std::this_thread::sleep_for(500ms);
    }
    const std::string log = log_dir + "/live_latency_flood.txt";
    gtr::test::Child live({gtr::test::guitarist_binary(), "live", "--midi-api", "jack", "--audio-api", "jack",
                           "--no-window", "--buffer", "64"},
                          log);
    std::string midi_in, audio_out;
    if (!wait_ports(probe.client(), "guitarist", midi_in, audio_out) || !probe.connect(midi_in, audio_out)) return 1;
    std::this_thread::sleep_for(1s);
    const long x0 = probe.xruns();
    std::this_thread::sleep_for(std::chrono::duration<double>(flood_s));
    const long idle_xruns = probe.xruns() - x0;
    const long rss0 = rss_kb(live.pid());
    const long x1 = probe.xruns();
    const long sent = probe.flood(flood_rate, flood_s);
    const long flood_xruns = probe.xruns() - x1;
    std::this_thread::sleep_for(1s);
    const long rss1 = rss_kb(live.pid());
    live.signal(SIGINT);
    int status = 0;
    live.wait(10000ms, status);
    const std::string err = live.stderr_text();
    std::smatch m;
    long received = -1, dropped = -1, late = -1, dropped_events = -1;
    if (std::regex_search(err, m, std::regex(R"(MIDI (\d+) messages received, (\d+) dropped)")))
      received = std::atol(m[1].str().c_str()), dropped = std::atol(m[2].str().c_str());
    if (std::regex_search(err, m, std::regex(R"((\d+) sound events, (\d+) late, (\d+) dropped)")))
      late = std::atol(m[2].str().c_str()), dropped_events = std::atol(m[3].str().c_str());
    std::printf("\nflood: %.0f MIDI events/s for %.0f s into guitarist live (64-frame period)\n", flood_rate, flood_s);
    std::printf("  sent %ld, received %ld, dropped (queue full) %ld; sound events late %ld, dropped %ld\n", sent,
                received, dropped, late, dropped_events);
    std::printf(
        "  xruns: %ld during the flood; %ld in the same time with guitarist live idle, %ld with no guitarist at all\n",
        flood_xruns, idle_xruns, base_xruns);
    if (fluid)
      std::printf("  peer, fluidsynth: %ld xruns during the same flood, %ld in the same time idle\n", fluid_flood_xruns,
                  fluid_idle_xruns);
    std::printf("  guitarist RSS: %ld kB before, %ld kB after (%+ld kB)\n", rss0, rss1, rss1 - rss0);
    std::printf("  exit status %d\n", WIFEXITED(status) ? WEXITSTATUS(status) : -1);
  }
  return 0;
}
