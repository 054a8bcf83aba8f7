// play_first_sound: how long after launch `guitarist play FILE` is first heard, on a private
// dummy-driver JACK server (no sound card), as a listener would measure it.
//
// Per file: the command is spawned (`play FILE --audio-api jack --no-window --quiet`) and timed from
// just before the spawn; a JACK client of this program connects its input to the command's output
// port as soon as that port exists, and its process callback stamps (steady clock) the first
// sample whose magnitude exceeds -40 dBFS. The first note's onset in the piece is printed beside
// it: time to first sound minus that onset is what the program itself adds (reading, planning,
// opening the stream). Then the command is stopped (SIGINT). The real `play` path end to end.
// `--window`: with the picture (no --no-window; needs a display, e.g. under xvfb-run).
// `--late S`: the command plays on until S seconds after launch (or its end) before it is stopped,
// and the events that reached the synth after their block had sounded are counted (play's own
// "late events": a window of the stream performed too late for the playhead, a dropout).
//
//   play_first_sound [--runs N] [--timeout S] [--late S] [--guitarist PATH] [--window] FILE.mid ...
//   (default: the built-in piece)
#include <jack/jack.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <thread>
#include <vector>

#include "gtr/core/builtin_piece.h"
#include "gtr/core/score.h"
#include "gtr/midi/smf_reader.h"
#include "jack_server.h"
#include "live_rig.h"

namespace {

using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

constexpr float kLoud = 0.01f;  // -40 dBFS

// The listening client: the steady-clock time of the first loud sample since it was armed.
class Listener {
 public:
  Listener() {
    client_ = jack_client_open("gtr_first_sound", JackNoStartServer, nullptr);
    if (!client_) return;
    in_ = jack_port_register(client_, "in", JACK_DEFAULT_AUDIO_TYPE, JackPortIsInput, 0);
    jack_set_process_callback(client_, &Listener::process, this);
    ok_ = in_ && jack_activate(client_) == 0;
  }
  ~Listener() {
    if (client_) jack_client_close(client_);
  }
  bool ok() const { return ok_; }
  void arm() { heard_ns_.store(0), armed_.store(true); }
  long long heard_ns() const { return heard_ns_.load(); }
  // Connects the first audio output port of a client whose name starts with `prefix`.
  bool connect(const char* prefix) {
    const char** p = jack_get_ports(client_, prefix, JACK_DEFAULT_AUDIO_TYPE, JackPortIsOutput);
    bool ok = false;
    for (int i = 0; p && p[i] && !ok; ++i) ok = jack_connect(client_, p[i], jack_port_name(in_)) == 0;
    if (p) jack_free(p);
    return ok;
  }
  void disconnect() { jack_port_disconnect(client_, in_); }

 private:
  static int process(jack_nframes_t n, void* self_v) {
    auto* self = static_cast<Listener*>(self_v);
    if (!self->armed_.load() || self->heard_ns_.load() != 0) return 0;
    const auto* in = static_cast<const float*>(jack_port_get_buffer(self->in_, n));
    for (jack_nframes_t i = 0; i < n; ++i)
      if (std::abs(in[i]) > kLoud) {
        // The cycle's own clock would be sharper by a period (1.3 ms at 64 frames): not needed here.
        self->heard_ns_.store(
            std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now().time_since_epoch()).count());
        break;
      }
    return 0;
  }
  jack_client_t* client_ = nullptr;
  jack_port_t* in_ = nullptr;
  bool ok_ = false;
  std::atomic<bool> armed_{false};
  std::atomic<long long> heard_ns_{0};
};

double first_onset_s(const std::string& file) {
  if (file.empty()) return gtr::builtin_romance().notes.front().onset_s;
  const gtr::Score s = gtr::midi::read_smf_file(file);
  return s.notes.empty() ? 0.0 : s.notes.front().onset_s;
}

// play's own count of late events, from its last line ("...; N late events, M dropped"); -1 if absent.
long late_events(const std::string& text) {
  const std::size_t at = text.rfind(" late events");
  if (at == std::string::npos) return -1;
  std::size_t b = at;
  while (b > 0 && std::isdigit(static_cast<unsigned char>(text[b - 1]))) --b;
  return b < at ? std::atol(text.substr(b, at - b).c_str()) : -1;
}

}  // namespace

int main(int argc, char** argv) {
  int runs = 3;
  double timeout_s = 120.0;
  double late_s = 0.0;
  std::vector<std::string> files;
  std::string guitarist = gtr::test::guitarist_binary();
  bool window = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--runs" && i + 1 < argc)
      runs = std::max(1, std::atoi(argv[++i]));
    else if (a == "--timeout" && i + 1 < argc)
      timeout_s = std::atof(argv[++i]);
    else if (a == "--late" && i + 1 < argc)
      late_s = std::atof(argv[++i]);
    else if (a == "--guitarist" && i + 1 < argc)
      guitarist = argv[++i];
    else if (a == "--window")
      window = true;
    else if (!a.empty() && a[0] == '-')
      return std::fprintf(stderr,
                          "usage: play_first_sound [--runs N] [--timeout S] [--late S] [--guitarist PATH] [--window] "
                          "FILE.mid ...\n"),
             2;
    else
      files.push_back(a);
  }
  if (files.empty()) files.push_back("");  // the built-in piece
  gtr::test::JackServer jack(256);
  if (!jack.ok()) return std::fprintf(stderr, "play_first_sound: jackd -d dummy did not start\n"), 1;
  Listener listener;
  if (!listener.ok()) return std::fprintf(stderr, "play_first_sound: no JACK client\n"), 1;
  const std::string log = (std::filesystem::temp_directory_path() / "play_first_sound_guitarist.txt").string();
  std::printf(
      "guitarist play%s to the first sample above -40 dBFS (dummy JACK driver, 256-frame period), median of %d runs\n",
      window ? " with its window" : "", runs);
  if (late_s > 0) std::printf("late: events late for their block over the first %.0f s of play, per run\n", late_s);
  std::printf("%-56s %9s %9s %9s %9s%s\n", "piece", "first s", "median s", "min s", "max s",
              late_s > 0 ? "  late" : "");
  int failures = 0;
  for (const std::string& file : files) {
    double onset = 0.0;
    try {
      onset = first_onset_s(file);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "%s: %s\n", file.c_str(), e.what());
      ++failures;
      continue;
    }
    std::vector<double> took;
    std::string lates;
    for (int r = 0; r < runs; ++r) {
      std::vector<std::string> args = {guitarist, "play"};
      if (!file.empty()) args.push_back(file);
      for (const char* a : {"--audio-api", "jack", "--quiet"}) args.emplace_back(a);
      if (!window) args.emplace_back("--no-window");
      listener.arm();
      const auto launched = Clock::now();
      gtr::test::Child play(args, log);
      bool connected = false;
      const auto until = launched + std::chrono::duration<double>(timeout_s);
      while (Clock::now() < until && listener.heard_ns() == 0) {
        if (!connected) connected = listener.connect("guitarist");
        int status = 0;
        if (play.wait(5ms, status)) break;  // it ended (an error, or a piece shorter than the wait)
      }
      const long long heard = listener.heard_ns();
      int status = 0;
      bool ended = false;
      if (late_s > 0 && heard != 0)
        while (!ended && Clock::now() < launched + std::chrono::duration<double>(late_s))
          ended = play.wait(20ms, status);
      if (!ended) play.signal(SIGINT);
      if (!ended && !play.wait(5000ms, status)) play.signal(SIGKILL), play.wait(2000ms, status);
      if (late_s > 0) lates += " " + std::to_string(late_events(play.stderr_text()));
      listener.disconnect();
      if (heard == 0) {
        std::fprintf(stderr, "%s: nothing heard within %.0f s: %s\n", file.c_str(), timeout_s,
                     play.stderr_text().c_str());
        ++failures;
        break;
      }
      took.push_back(
          static_cast<double>(
              heard - std::chrono::duration_cast<std::chrono::nanoseconds>(launched.time_since_epoch()).count()) *
          1e-9);
      std::this_thread::sleep_for(200ms);
    }
    if (took.empty()) continue;
    std::sort(took.begin(), took.end());
    const std::string name = file.empty() ? "built-in piece" : std::filesystem::path(file).filename().string();
    std::printf("%-56s %9.3f %9.3f %9.3f %9.3f %s\n", name.c_str(), onset, took[took.size() / 2], took.front(),
                took.back(), lates.c_str());
    std::fflush(stdout);
  }
  return failures ? 1 : 0;
}
