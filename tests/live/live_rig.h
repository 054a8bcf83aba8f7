// Test rig for `guitarist live` over a private dummy JACK server: the command as a child process,
// a keyboard (an RtMidi output) playing into its MIDI port, a JACK recorder client on its audio
// output, and a pitch estimator for what was recorded. Everything cleans up in its destructor.
#pragma once

#include <fcntl.h>
#include <jack/jack.h>
#include <jack/midiport.h>
#include <rtmidi/RtMidi.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

extern char** environ;

namespace gtr::test {

inline std::string guitarist_binary() { return std::string(GTR_BINARY_DIR) + "/src/app/guitarist"; }

// A child process with stderr captured to a file; killed (SIGKILL) if still running at the end.
class Child {
 public:
  Child(const std::vector<std::string>& args, const std::string& stderr_path) : stderr_path_(stderr_path) {
    std::vector<char*> argv;
    for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_addopen(&fa, 0, "/dev/null", O_RDONLY, 0);
    posix_spawn_file_actions_addopen(&fa, 1, "/dev/null", O_WRONLY, 0);
    posix_spawn_file_actions_addopen(&fa, 2, stderr_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (posix_spawn(&pid_, argv[0], &fa, nullptr, argv.data(), environ) != 0) pid_ = -1;
    posix_spawn_file_actions_destroy(&fa);
  }
  ~Child() {
    if (pid_ > 0 && !exited_) {
      ::kill(pid_, SIGKILL);
      ::waitpid(pid_, nullptr, 0);
    }
  }
  Child(const Child&) = delete;
  Child& operator=(const Child&) = delete;

  bool started() const { return pid_ > 0; }
  pid_t pid() const { return pid_; }
  void signal(int sig) const { ::kill(pid_, sig); }
  // Waits up to `limit` for the exit; true when it exited, with the raw status in `status`.
  bool wait(std::chrono::milliseconds limit, int& status) {
    const auto until = std::chrono::steady_clock::now() + limit;
    while (std::chrono::steady_clock::now() < until) {
      if (::waitpid(pid_, &status, WNOHANG) == pid_) {
        exited_ = true;
        return true;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    return false;
  }
  std::string stderr_text() const {
    std::ifstream in(stderr_path_);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
  }

 private:
  std::string stderr_path_;
  pid_t pid_ = -1;
  bool exited_ = false;
};

// A JACK client with one audio input port that records into a preallocated buffer.
class JackRecorder {
 public:
  explicit JackRecorder(double max_seconds = 60.0) {
    client_ = jack_client_open("gtr_test_rec", JackNoStartServer, nullptr);
    if (!client_) return;
    rate_ = jack_get_sample_rate(client_);
    buffer_.assign(static_cast<std::size_t>(max_seconds * rate_), 0.0f);
    port_ = jack_port_register(client_, "in", JACK_DEFAULT_AUDIO_TYPE, JackPortIsInput, 0);
    jack_set_process_callback(client_, &JackRecorder::process, this);
    ok_ = port_ && jack_activate(client_) == 0;
  }
  ~JackRecorder() {
    if (client_) jack_client_close(client_);
  }
  JackRecorder(const JackRecorder&) = delete;
  JackRecorder& operator=(const JackRecorder&) = delete;

  bool ok() const { return ok_; }
  double rate() const { return rate_; }
  jack_client_t* client() const { return client_; }
  // Waits for `source` to exist, then connects it to our input.
  bool connect_from(const std::string& source, std::chrono::milliseconds limit = std::chrono::milliseconds(10000)) {
    const auto until = std::chrono::steady_clock::now() + limit;
    while (std::chrono::steady_clock::now() < until) {
      // The port exists before its client is active, and connecting fails until then: retry.
      if (jack_port_by_name(client_, source.c_str()) &&
          jack_connect(client_, source.c_str(), jack_port_name(port_)) == 0) {
        connected_at_ = frames();
        return true;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    return false;
  }
  std::size_t frames() const { return count_.load(std::memory_order_acquire); }
  // Waits until the recording holds `frame` frames (JACK's clock, not ours: a slow or sanitized
  // client or server runs behind the wall clock). Samples below frames() are written once and
  // published by the acquire load, so reading them races nothing. False after `limit`.
  bool wait_for(std::size_t frame, std::chrono::milliseconds limit = std::chrono::milliseconds(20000)) const {
    const std::size_t want = std::min(frame, buffer_.size());
    const auto until = std::chrono::steady_clock::now() + limit;
    while (frames() < want) {
      if (std::chrono::steady_clock::now() > until) return false;
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    return true;
  }
  // frames() when connect_from() succeeded: what came before is silence from before the source
  // was connected (this client starts counting when it activates, not when it is connected).
  std::size_t connected_at() const { return connected_at_; }
  const std::vector<float>& samples() const { return buffer_; }

 private:
  static int process(jack_nframes_t n, void* self_v) {
    auto* self = static_cast<JackRecorder*>(self_v);
    const auto* in = static_cast<const float*>(jack_port_get_buffer(self->port_, n));
    std::size_t at = self->count_.load(std::memory_order_relaxed);
    for (jack_nframes_t i = 0; i < n && at < self->buffer_.size(); ++i) self->buffer_[at++] = in[i];
    self->count_.store(at, std::memory_order_release);
    return 0;
  }
  jack_client_t* client_ = nullptr;
  jack_port_t* port_ = nullptr;
  double rate_ = 48000.0;
  std::vector<float> buffer_;
  std::atomic<std::size_t> count_{0};
  std::size_t connected_at_ = 0;
  bool ok_ = false;
};

// A sample-accurate keyboard and ear in one JACK client: it writes each MIDI message at a known
// frame of a cycle (jack_midi_event_write) and records its audio input on the same frame clock, so
// "the note-on went out at frame F" and "the first loud sample came at frame G" are both frames of
// this client's recording.
class JackProbe {
 public:
  explicit JackProbe(double max_seconds = 60.0) {
    client_ = jack_client_open("gtr_test_probe", JackNoStartServer, nullptr);
    if (!client_) return;
    rate_ = jack_get_sample_rate(client_);
    period_ = jack_get_buffer_size(client_);
    buffer_.assign(static_cast<std::size_t>(max_seconds * rate_), 0.0f);
    midi_out_ = jack_port_register(client_, "midi_out", JACK_DEFAULT_MIDI_TYPE, JackPortIsOutput, 0);
    audio_in_ = jack_port_register(client_, "in", JACK_DEFAULT_AUDIO_TYPE, JackPortIsInput, 0);
    jack_set_process_callback(client_, &JackProbe::process, this);
    ok_ = midi_out_ && audio_in_ && jack_activate(client_) == 0;
  }
  ~JackProbe() {
    if (client_) jack_client_close(client_);
  }
  JackProbe(const JackProbe&) = delete;
  JackProbe& operator=(const JackProbe&) = delete;

  bool ok() const { return ok_; }
  double rate() const { return rate_; }
  unsigned period() const { return period_; }
  // Connects our MIDI out to `midi_in` and `audio_out` to our input (retrying until both exist).
  bool connect(const std::string& midi_in, const std::string& audio_out,
               std::chrono::milliseconds limit = std::chrono::milliseconds(10000)) {
    const auto until = std::chrono::steady_clock::now() + limit;
    while (std::chrono::steady_clock::now() < until) {
      const bool a = jack_port_connected_to(midi_out_, midi_in.c_str()) ||
                     jack_connect(client_, jack_port_name(midi_out_), midi_in.c_str()) == 0;
      const bool b = jack_port_connected_to(audio_in_, audio_out.c_str()) ||
                     jack_connect(client_, audio_out.c_str(), jack_port_name(audio_in_)) == 0;
      if (a && b) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    return false;
  }
  // Sends a 3-byte message at `offset` frames into the next cycle; returns the frame of our
  // recording it went out at (or -1 if the process callback did not take it within 2 s).
  long send(unsigned char status, unsigned char data1, unsigned char data2, unsigned offset = 0) {
    msg_[0] = status, msg_[1] = data1, msg_[2] = data2;
    offset_ = offset % period_;
    sent_at_.store(-2);
    armed_.store(true, std::memory_order_release);
    const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(2);
    while (sent_at_.load() == -2 && std::chrono::steady_clock::now() < until)
      std::this_thread::sleep_for(std::chrono::microseconds(200));
    return sent_at_.load() == -2 ? -1 : sent_at_.load();
  }
  std::size_t frames() const { return count_.load(std::memory_order_acquire); }
  const std::vector<float>& samples() const { return buffer_; }
  // Waits until the last `n` frames recorded are all below `level` (or `limit` passes).
  bool wait_quiet(float level, std::size_t n, std::chrono::milliseconds limit = std::chrono::milliseconds(3000)) const {
    const auto until = std::chrono::steady_clock::now() + limit;
    while (std::chrono::steady_clock::now() < until) {
      const std::size_t end = frames();
      if (end >= n) {
        bool quiet = true;
        for (std::size_t i = end - n; i < end && quiet; ++i) quiet = std::abs(buffer_[i]) < level;
        if (quiet) return true;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    return false;
  }
  // The first frame at or after `from` whose sample exceeds `level`, waiting up to `limit` for it.
  long first_loud(std::size_t from, float level,
                  std::chrono::milliseconds limit = std::chrono::milliseconds(2000)) const {
    const auto until = std::chrono::steady_clock::now() + limit;
    std::size_t i = from;
    while (true) {
      const std::size_t end = frames();
      for (; i < end; ++i)
        if (std::abs(buffer_[i]) > level) return static_cast<long>(i);
      if (std::chrono::steady_clock::now() >= until) return -1;
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
  }

 private:
  static int process(jack_nframes_t n, void* self_v) {
    auto* self = static_cast<JackProbe*>(self_v);
    void* out = jack_port_get_buffer(self->midi_out_, n);
    jack_midi_clear_buffer(out);
    const std::size_t at = self->count_.load(std::memory_order_relaxed);
    if (self->armed_.load(std::memory_order_acquire)) {
      const jack_nframes_t k = self->offset_ < n ? self->offset_ : 0;
      if (jack_midi_event_write(out, k, self->msg_, 3) == 0) self->sent_at_.store(static_cast<long>(at + k));
      self->armed_.store(false, std::memory_order_release);
    }
    const auto* in = static_cast<const float*>(jack_port_get_buffer(self->audio_in_, n));
    std::size_t i = at;
    for (jack_nframes_t f = 0; f < n && i < self->buffer_.size(); ++f) self->buffer_[i++] = in[f];
    self->count_.store(i, std::memory_order_release);
    return 0;
  }
  jack_client_t* client_ = nullptr;
  jack_port_t* midi_out_ = nullptr;
  jack_port_t* audio_in_ = nullptr;
  double rate_ = 48000.0;
  unsigned period_ = 64;
  std::vector<float> buffer_;
  std::atomic<std::size_t> count_{0};
  std::atomic<bool> armed_{false};
  unsigned char msg_[3] = {0, 0, 0};  // written before armed_ is set, read after (release/acquire)
  unsigned offset_ = 0;
  std::atomic<long> sent_at_{-2};
  bool ok_ = false;
};

// Waits for an RtMidi output port whose name contains every needle; opens it.
inline bool open_port_named(RtMidiOut& out, const std::string& a, const std::string& b,
                            std::chrono::milliseconds limit = std::chrono::milliseconds(10000)) {
  const auto until = std::chrono::steady_clock::now() + limit;
  while (std::chrono::steady_clock::now() < until) {
    for (unsigned i = 0; i < out.getPortCount(); ++i) {
      const std::string name = out.getPortName(i);
      if (name.find(a) != std::string::npos && name.find(b) != std::string::npos) {
        out.openPort(i);
        return true;
      }
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return false;
}

inline double rms(const std::vector<float>& x, std::size_t from, std::size_t n) {
  double s = 0.0;
  for (std::size_t i = from; i < from + n && i < x.size(); ++i) s += double(x[i]) * x[i];
  return std::sqrt(s / double(n));
}

// The fundamental of x[from, from + n) by YIN (de Cheveigné & Kawahara 2002): the first dip of the
// cumulative-mean-normalised difference function below 0.15, refined by a parabola. 0 if none.
inline double yin_hz(const std::vector<float>& x, std::size_t from, std::size_t n, double rate, double fmin = 60.0,
                     double fmax = 1200.0) {
  const std::size_t max_lag = static_cast<std::size_t>(rate / fmin), min_lag = static_cast<std::size_t>(rate / fmax);
  if (from + n + max_lag > x.size() || n <= max_lag) return 0.0;
  const std::size_t w = n - max_lag;
  std::vector<double> d(max_lag + 1, 0.0), cm(max_lag + 1, 1.0);
  for (std::size_t tau = 1; tau <= max_lag; ++tau) {
    double s = 0.0;
    for (std::size_t i = 0; i < w; ++i) {
      const double diff = double(x[from + i]) - x[from + i + tau];
      s += diff * diff;
    }
    d[tau] = s;
  }
  double running = 0.0;
  for (std::size_t tau = 1; tau <= max_lag; ++tau) {
    running += d[tau];
    cm[tau] = running > 0 ? d[tau] * double(tau) / running : 1.0;
  }
  for (std::size_t tau = std::max<std::size_t>(min_lag, 2); tau < max_lag; ++tau) {
    if (cm[tau] < 0.15) {
      while (tau + 1 < max_lag && cm[tau + 1] < cm[tau]) ++tau;
      const double a = cm[tau - 1], b = cm[tau], c = cm[tau + 1];
      const double den = a - 2 * b + c;
      const double shift = den != 0 ? 0.5 * (a - c) / den : 0.0;
      return rate / (double(tau) + shift);
    }
  }
  return 0.0;
}

inline double hz_to_midi(double hz) { return 69.0 + 12.0 * std::log2(hz / 440.0); }

}  // namespace gtr::test
