#include "signals.h"

#include <unistd.h>

#include <atomic>
#include <csignal>

#include "gtr/core/atomic_file.h"

namespace gtr::app {

namespace {

std::atomic<bool> g_soft{false};
std::atomic<int> g_signal{0};

extern "C" void on_terminate_signal(int sig) {
  // Only async-signal-safe calls here.
  if (g_soft.load() && g_signal.exchange(sig) == 0) return;  // the loop will stop cleanly
  gtr::remove_temporaries_from_signal_handler();
  const char msg[] = "guitarist: interrupted\n";
  [[maybe_unused]] auto n = ::write(2, msg, sizeof msg - 1);
  ::_exit(128 + sig);
}

}  // namespace

void install_signal_handlers() {
  std::signal(SIGINT, on_terminate_signal);
  std::signal(SIGTERM, on_terminate_signal);
}

void set_soft_stop(bool enabled) { g_soft.store(enabled); }
bool stop_requested() { return g_signal.load() != 0; }
int stop_signal() { return g_signal.load(); }

}  // namespace gtr::app
