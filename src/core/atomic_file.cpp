#include "gtr/core/atomic_file.h"

#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <atomic>

#include "gtr/core/error.h"

namespace gtr {

namespace {

// A fixed table rather than a container, so the signal handler can walk it without allocating.
struct Slot {
  std::atomic<bool> used{false};
  char path[4096] = {};
};
Slot g_slots[16];

}  // namespace

std::string temporary_name_for(const std::string& path) {
  std::filesystem::path p(path);
  std::string name = "." + p.filename().string() + ".tmp" + std::to_string(::getpid());
  return (p.parent_path() / name).string();
}

void register_temporary(const std::string& path) {
  if (path.size() >= sizeof(Slot::path)) return;
  for (Slot& slot : g_slots) {
    bool expected = false;
    if (slot.used.load() || !slot.used.compare_exchange_strong(expected, true)) continue;
    std::memcpy(slot.path, path.c_str(), path.size() + 1);
    return;
  }
}

void unregister_temporary(const std::string& path) {
  for (Slot& slot : g_slots)
    if (slot.used.load() && path == slot.path) {
      slot.path[0] = 0;
      slot.used.store(false);
    }
}

void remove_temporaries_from_signal_handler() {
  for (Slot& slot : g_slots)
    if (slot.used.load() && slot.path[0]) ::unlink(slot.path);
}

void check_output_path(const std::string& path) {
  if (path.empty()) throw InputError("an output file name is empty");
  const std::filesystem::path parent = std::filesystem::path(path).parent_path();
  if (!parent.empty() && !std::filesystem::is_directory(parent))
    throw InputError(path + ": cannot write: folder '" + parent.string() + "' does not exist");
  if (std::filesystem::is_directory(path)) throw InputError(path + ": cannot write: it is a directory");
  if (::access(parent.empty() ? "." : parent.c_str(), W_OK) != 0)
    throw InputError(path + ": cannot write: folder '" + (parent.empty() ? std::string(".") : parent.string()) + "' is not writable");
}

void write_file_atomically(const std::string& path, std::string_view contents) {
  check_output_path(path);
  const std::string tmp = temporary_name_for(path);
  register_temporary(tmp);
  std::FILE* f = std::fopen(tmp.c_str(), "wb");
  if (!f) {
    unregister_temporary(tmp);
    throw InputError(path + ": cannot write: " + std::strerror(errno));
  }
  const std::size_t written = std::fwrite(contents.data(), 1, contents.size(), f);
  const bool flushed = std::fflush(f) == 0;
  const int saved_errno = errno;
  const bool closed = std::fclose(f) == 0;
  if (written != contents.size() || !flushed || !closed) {
    std::remove(tmp.c_str());
    unregister_temporary(tmp);
    throw InputError(path + ": write failed: " + std::strerror(saved_errno ? saved_errno : EIO));
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  unregister_temporary(tmp);
  if (ec) {
    std::remove(tmp.c_str());
    throw InputError(path + ": cannot write: " + ec.message());
  }
}

}  // namespace gtr
