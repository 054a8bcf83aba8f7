#include "gtr/core/atomic_file.h"

#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <utility>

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
    throw InputError(path + ": cannot write: folder '" + (parent.empty() ? std::string(".") : parent.string()) +
                     "' is not writable");
}

void write_file_atomically(const std::string& path, std::string_view contents) {
  AtomicFileWriter out(path);
  out.write(contents);
  out.commit();
}

AtomicFileWriter::AtomicFileWriter(std::string path) : path_(std::move(path)) {
  check_output_path(path_);
  tmp_ = temporary_name_for(path_);
  register_temporary(tmp_);
  file_ = std::fopen(tmp_.c_str(), "wb");
  if (!file_) {
    const int err = errno;
    unregister_temporary(tmp_);
    throw InputError(path_ + ": cannot write: " + std::strerror(err));
  }
}

AtomicFileWriter::~AtomicFileWriter() {
  if (!file_) return;
  std::fclose(file_);
  std::remove(tmp_.c_str());
  unregister_temporary(tmp_);
}

void AtomicFileWriter::fail(const char* what, int err) {
  if (file_) std::fclose(file_);
  file_ = nullptr;
  std::remove(tmp_.c_str());
  unregister_temporary(tmp_);
  throw InputError(path_ + ": " + what + ": " + std::strerror(err ? err : EIO));
}

void AtomicFileWriter::write(std::string_view bytes) {
  if (!file_) throw InputError(path_ + ": write after commit");
  if (std::fwrite(bytes.data(), 1, bytes.size(), file_) != bytes.size()) fail("write failed", errno);
}

void AtomicFileWriter::commit() {
  if (!file_) throw InputError(path_ + ": committed twice");
  const bool flushed = std::fflush(file_) == 0;
  const int saved_errno = errno;
  const bool closed = std::fclose(file_) == 0;
  file_ = nullptr;
  if (!flushed || !closed) {
    std::remove(tmp_.c_str());
    unregister_temporary(tmp_);
    throw InputError(path_ + ": write failed: " + std::strerror(saved_errno ? saved_errno : EIO));
  }
  std::error_code ec;
  std::filesystem::rename(tmp_, path_, ec);
  unregister_temporary(tmp_);
  if (ec) {
    std::remove(tmp_.c_str());
    throw InputError(path_ + ": cannot write: " + ec.message());
  }
}

}  // namespace gtr
