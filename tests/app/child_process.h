// Runs the built `guitarist` as a child process (fork + exec, no shell) with what the failure tests
// need: a file-size limit (a full disk), a non-root user (an unreadable file when the tests run as
// root), and a signal sent once a condition holds (an interrupted render). Also a tiny SMF writer
// for the pathological inputs: raw events, so a tempo change every tick can be written.
#pragma once

#include <fcntl.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "scratch.h"
#include "shared_data.h"

namespace gtr::test {

struct ChildResult {
  int exit_code = -1;  // -1 when killed by a signal
  int term_signal = 0;
  std::string out, err;
  bool timed_out = false;
  long peak_rss_kb = 0;  // the child's ru_maxrss (wait4)
  int lines_of_err() const {
    int n = 0;
    for (char c : err) n += c == '\n';
    return n;
  }
};

struct ChildOptions {
  long file_size_limit_bytes = -1;  // RLIMIT_FSIZE; SIGXFSZ is ignored so writes fail with EFBIG
  bool as_nobody = false;           // setuid(65534) when running as root
  int signal = 0;                   // sent once `when` returns true (polled every 10 ms)
  std::function<bool()> when;       // with no signal: polled until true (the test acts in it)
  double timeout_s = 300.0;         // then SIGKILL and timed_out
  std::vector<std::string> env;     // extra NAME=value
};

// Whether process `pid` has a handler installed for `sig` (SigCgt in /proc/PID/status).
inline bool catches_signal(pid_t pid, int sig) {
  std::ifstream f("/proc/" + std::to_string(pid) + "/status");
  std::string line;
  while (std::getline(f, line))
    if (line.rfind("SigCgt:", 0) == 0) return (std::stoull(line.substr(7), nullptr, 16) >> (sig - 1)) & 1u;
  return false;
}

inline std::string slurp(const std::filesystem::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

// A fresh empty folder under the temp dir, writable by everyone (the nobody child writes there).
inline std::filesystem::path fresh_dir(const std::string& name) {
  const auto d = std::filesystem::temp_directory_path() / ("gtr_fail_" + std::to_string(::getpid()) + "_" + name);
  std::filesystem::remove_all(d);
  removed_after_a_clean_run(d);
  ::chmod(d.c_str(), 0777);
  return d;
}

inline ChildResult run_guitarist(const std::vector<std::string>& args, const ChildOptions& o = {}) {
  const auto io = fresh_dir("io");
  const std::string out_path = (io / "stdout").string(), err_path = (io / "stderr").string();
  const std::string bin = guitarist_binary().string();
  std::vector<std::string> argv_s{bin};
  argv_s.insert(argv_s.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& a : argv_s) argv.push_back(a.data());
  argv.push_back(nullptr);
  std::vector<std::string> env_s;
  for (char** e = environ; *e; ++e) env_s.emplace_back(*e);
  env_s.insert(env_s.end(), o.env.begin(), o.env.end());
  std::vector<char*> envp;
  for (auto& e : env_s) envp.push_back(e.data());
  envp.push_back(nullptr);

  const pid_t pid = ::fork();
  if (pid == 0) {
    const int fo = ::open(out_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0666);
    const int fe = ::open(err_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0666);
    const int fi = ::open("/dev/null", O_RDONLY);
    if (fo < 0 || fe < 0 || fi < 0) ::_exit(125);
    ::dup2(fi, 0), ::dup2(fo, 1), ::dup2(fe, 2);
    ::setpgid(0, 0);  // own group: a signal to it reaches ffmpeg too, as a Ctrl-C would
    if (o.file_size_limit_bytes >= 0) {
      ::signal(SIGXFSZ, SIG_IGN);
      const rlimit r{static_cast<rlim_t>(o.file_size_limit_bytes), static_cast<rlim_t>(o.file_size_limit_bytes)};
      ::setrlimit(RLIMIT_FSIZE, &r);
    }
    if (o.as_nobody && ::geteuid() == 0) {
      if (::setgid(65534) != 0 || ::setuid(65534) != 0) ::_exit(126);
    }
    ::execve(bin.c_str(), argv.data(), envp.data());
    ::_exit(127);
  }
  ChildResult r;
  const auto start = std::chrono::steady_clock::now();
  bool signalled = false;
  int status = 0;
  for (;;) {
    rusage ru{};
    const pid_t w = ::wait4(pid, &status, WNOHANG, &ru);
    if (w == pid) {
      r.peak_rss_kb = ru.ru_maxrss;
      break;
    }
    const double t = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (t > o.timeout_s) {
      ::kill(-pid, SIGKILL);
      ::waitpid(pid, &status, 0);
      r.timed_out = true;
      break;
    }
    // Only once the child catches the signal: on a loaded machine it may take longer than the
    // condition's delay to get as far as installing its handlers, and would die of the default action.
    if (!signalled && o.when && (!o.signal || catches_signal(pid, o.signal)) && o.when()) {
      if (o.signal) ::kill(pid, o.signal);
      signalled = true;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  if (WIFEXITED(status)) r.exit_code = WEXITSTATUS(status);
  if (WIFSIGNALED(status)) r.term_signal = WTERMSIG(status);
  r.out = slurp(out_path);
  r.err = slurp(err_path);
  std::filesystem::remove_all(io);
  return r;
}

// --- a minimal SMF writer (format 0 or 1), events given with absolute ticks -------------------

struct SmfEvent {
  std::uint32_t tick;
  std::vector<std::uint8_t> bytes;  // status + data, or FF type len data for meta events
};

inline SmfEvent note_on(std::uint32_t tick, int pitch, int velocity = 80, int channel = 0) {
  return {tick,
          {static_cast<std::uint8_t>(0x90 | channel), static_cast<std::uint8_t>(pitch),
           static_cast<std::uint8_t>(velocity)}};
}
inline SmfEvent note_off(std::uint32_t tick, int pitch, int channel = 0) {
  return {tick, {static_cast<std::uint8_t>(0x80 | channel), static_cast<std::uint8_t>(pitch), 0}};
}
inline SmfEvent tempo(std::uint32_t tick, std::uint32_t us_per_quarter) {
  return {tick,
          {0xFF, 0x51, 0x03, static_cast<std::uint8_t>(us_per_quarter >> 16),
           static_cast<std::uint8_t>(us_per_quarter >> 8), static_cast<std::uint8_t>(us_per_quarter)}};
}

// One track chunk; events must be sorted by tick.
inline std::vector<std::uint8_t> smf_bytes(const std::vector<SmfEvent>& events, int ticks_per_quarter = 480) {
  auto be32 = [](std::vector<std::uint8_t>& v, std::uint32_t x) {
    for (int s = 24; s >= 0; s -= 8) v.push_back(static_cast<std::uint8_t>(x >> s));
  };
  std::vector<std::uint8_t> track;
  std::uint32_t last = 0;
  for (const SmfEvent& e : events) {
    std::uint32_t delta = e.tick - last;
    last = e.tick;
    std::uint8_t vlq[5];
    int n = 0;
    vlq[n++] = delta & 0x7F;
    while (delta >>= 7) vlq[n++] = static_cast<std::uint8_t>(0x80 | (delta & 0x7F));
    while (n) track.push_back(vlq[--n]);
    track.insert(track.end(), e.bytes.begin(), e.bytes.end());
  }
  track.insert(track.end(), {0x00, 0xFF, 0x2F, 0x00});
  std::vector<std::uint8_t> f{'M',
                              'T',
                              'h',
                              'd',
                              0,
                              0,
                              0,
                              6,
                              0,
                              0,
                              0,
                              1,
                              static_cast<std::uint8_t>(ticks_per_quarter >> 8),
                              static_cast<std::uint8_t>(ticks_per_quarter)};
  f.insert(f.end(), {'M', 'T', 'r', 'k'});
  be32(f, static_cast<std::uint32_t>(track.size()));
  f.insert(f.end(), track.begin(), track.end());
  return f;
}

inline void write_bytes(const std::filesystem::path& p, const std::vector<std::uint8_t>& b) {
  std::ofstream f(p, std::ios::binary);
  f.write(reinterpret_cast<const char*>(b.data()), static_cast<std::streamsize>(b.size()));
}

}  // namespace gtr::test
