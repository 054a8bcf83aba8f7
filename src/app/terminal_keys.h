// Keys from the terminal while a real-time command runs (space, arrows, + and -), without Enter:
// raw mode on a TTY for the object's lifetime, restored on destruction. Main thread only.
#pragma once

#include <termios.h>

namespace gtr::app {

enum class Key { kNone, kSpace, kLeft, kRight, kPlus, kMinus, kQuit };

class TerminalKeys {
 public:
  TerminalKeys();
  ~TerminalKeys();
  TerminalKeys(const TerminalKeys&) = delete;
  TerminalKeys& operator=(const TerminalKeys&) = delete;
  bool active() const { return active_; }
  Key poll();  // never blocks

 private:
  bool active_ = false;
  termios saved_{};
};

}  // namespace gtr::app
