#include "terminal_keys.h"

#include <poll.h>
#include <unistd.h>

namespace gtr::app {

TerminalKeys::TerminalKeys() {
  if (!::isatty(STDIN_FILENO) || ::tcgetattr(STDIN_FILENO, &saved_) != 0) return;
  termios raw = saved_;
  raw.c_lflag &= static_cast<tcflag_t>(~(ICANON | ECHO));
  raw.c_cc[VMIN] = 0;
  raw.c_cc[VTIME] = 0;
  active_ = ::tcsetattr(STDIN_FILENO, TCSANOW, &raw) == 0;
}

TerminalKeys::~TerminalKeys() {
  if (active_) ::tcsetattr(STDIN_FILENO, TCSANOW, &saved_);
}

Key TerminalKeys::poll() {
  if (!active_) return Key::kNone;
  pollfd p{STDIN_FILENO, POLLIN, 0};
  if (::poll(&p, 1, 0) <= 0) return Key::kNone;
  unsigned char c[3] = {};
  const ssize_t n = ::read(STDIN_FILENO, c, sizeof c);
  if (n <= 0) return Key::kNone;
  if (c[0] == ' ') return Key::kSpace;
  if (c[0] == '+' || c[0] == '=') return Key::kPlus;
  if (c[0] == '-' || c[0] == '_') return Key::kMinus;
  if (c[0] == 'q') return Key::kQuit;
  if (n == 3 && c[0] == 0x1b && c[1] == '[') {
    if (c[2] == 'C') return Key::kRight;
    if (c[2] == 'D') return Key::kLeft;
  }
  return Key::kNone;
}

}  // namespace gtr::app
