// A private JACK server on the dummy driver for one test (no sound card needed). Each instance
// gets its own server name, exported as JACK_DEFAULT_SERVER so clients in this process and its
// children find it; the destructor stops it, also when the test fails, and a test process that
// dies without its destructor takes the server with it (parent-death signal, see spawn_server).
#pragma once

#include <fcntl.h>
#include <signal.h>
#include <sys/file.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <thread>

namespace gtr::test {

class JackServer {
 public:
  explicit JackServer(int period_frames = 64, int rate = 48000) {
    // One server name for every test run on this machine (see start()): a machine-wide lock, held
    // until the destructor, keeps test runs of other build trees from starting the same server at
    // once (the ctest "jack" resource lock only orders the tests of one run).
    lock_fd_ = ::open("/tmp/gtr-jack-tests.lock", O_RDWR | O_CREAT | O_CLOEXEC, 0666);
    if (lock_fd_ >= 0) ::flock(lock_fd_, LOCK_EX);
    // A loaded machine can make the first start miss its deadline: try once more, fresh.
    // A stale server of the same name (left by a killed run, perhaps of another checkout) makes
    // our jackd exit at once while jack_wait answers for the stale one: then try the next name.
    for (int attempt = 0; attempt < 3 && !ok_; ++attempt) {
      if (attempt > 0) stop();
      start(period_frames, rate, attempt);
    }
  }
  ~JackServer() {
    stop();
    if (lock_fd_ >= 0) ::close(lock_fd_);
  }
  JackServer(const JackServer&) = delete;
  JackServer& operator=(const JackServer&) = delete;

  bool ok() const { return ok_; }
  const std::string& name() const { return name_; }
  void stop() {
    if (pid_ <= 0) return;
    ::kill(-pid_, SIGTERM);
    for (int i = 0; i < 50; ++i) {
      if (::waitpid(pid_, nullptr, WNOHANG) == pid_) {
        pid_ = -1;
        return;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    ::kill(-pid_, SIGKILL);
    ::waitpid(pid_, nullptr, 0);
    pid_ = -1;
  }

 private:
  void start(int period_frames, int rate, int attempt) {
    // A fixed name per checkout: JACK keeps at most 8 servers in its registry and reclaims a dead
    // one only under the same name, so unique names would run out after a few killed servers. The
    // "jack" ctest resource lock keeps two tests of one checkout from sharing it; the checkout in
    // the name keeps the suites of two checkouts (worktrees) run at once apart.
    const std::string base = checkout_name();
    name_ = attempt == 0 ? base : attempt == 1 ? base + "_retry" : base + "_" + std::to_string(::getpid());
    if (running(name_)) return;  // not ours: leave it alone, try the next name
    ::setenv("JACK_DEFAULT_SERVER", name_.c_str(), 1);
    ::setenv("JACK_NO_AUDIO_RESERVATION", "1", 1);
    std::string p = std::to_string(period_frames), r = std::to_string(rate);
    // --sync: the server waits for every client each cycle, so a client that is late on a loaded
    // machine delays the cycle instead of having its MIDI and audio for that cycle dropped.
    const char* argv[] = {"jackd", "--no-realtime", "--sync", "-n",      name_.c_str(), "-d", "dummy",
                          "-r",    r.c_str(),       "-p",     p.c_str(), nullptr};
    ok_ = spawn_server(argv);
    if (!ok_) return;
    // jack_wait -w blocks until the server answers (or times out).
    const std::string wait = "jack_wait -s " + name_ + " -w -t 10 >/dev/null 2>&1";
    ok_ = std::system(wait.c_str()) == 0;
    if (ok_ && ::waitpid(pid_, nullptr, WNOHANG) != 0) {  // ours is gone: the one answering is not ours
      pid_ = -1;
      ok_ = false;
    }
  }
  // fork + exec rather than posix_spawn, for what the child must set up before exec: its own process
  // group (a ^C or ctest's kill of the test's group does not reach it directly; stop() signals the
  // whole group) and a parent-death signal, so that a test that dies without running the destructor
  // (a sanitizer's halt_on_error, a crash, SIGKILL on a timeout) does not leave a jackd running.
  // PR_SET_PDEATHSIG fires when the *thread* that forked exits: construct JackServer on the test's
  // own thread (every test does). Only async-signal-safe calls between fork and exec.
  bool spawn_server(const char* const* argv) {
    const pid_t parent = ::getpid();
    const pid_t pid = ::fork();
    if (pid < 0) return false;
    if (pid == 0) {
      ::setpgid(0, 0);
      ::prctl(PR_SET_PDEATHSIG, SIGKILL);
      if (::getppid() != parent) ::_exit(127);  // the parent died before prctl
      const int null = ::open("/dev/null", O_WRONLY);
      if (null >= 0) ::dup2(null, 1), ::dup2(null, 2);
      ::execvp(argv[0], const_cast<char* const*>(argv));
      ::_exit(127);
    }
    ::setpgid(pid, pid);  // also from here, so stop() finds the group whoever runs first
    pid_ = pid;
    return true;
  }
  // "gtrtest_" and a hash of the checkout this test binary was built in (the path of
  // /proc/self/exe up to its "/build"), so that each worktree has its own server name.
  static std::string checkout_name() {
    char exe[4096] = {0};
    const ssize_t n = ::readlink("/proc/self/exe", exe, sizeof exe - 1);
    std::string path = n > 0 ? std::string(exe, static_cast<std::size_t>(n)) : std::string();
    const std::size_t b = path.rfind("/build");
    if (b != std::string::npos) path.resize(b);
    std::uint32_t h = 2166136261u;  // FNV-1a
    for (unsigned char c : path) h = (h ^ c) * 16777619u;
    char hex[16];
    std::snprintf(hex, sizeof hex, "%06x", h & 0xFFFFFFu);
    return std::string("gtrtest_") + hex;
  }
  // Whether a server of that name answers already (jack_wait -c prints "running" or "not running").
  static bool running(const std::string& name) {
    FILE* p = ::popen(("jack_wait -s " + name + " -c 2>/dev/null").c_str(), "r");
    if (!p) return false;
    char line[64] = {0};
    const bool got = std::fgets(line, sizeof line, p) != nullptr;
    ::pclose(p);
    return got && std::string(line).rfind("running", 0) == 0;
  }
  std::string name_;
  pid_t pid_ = -1;
  bool ok_ = false;
  int lock_fd_ = -1;
};

}  // namespace gtr::test
