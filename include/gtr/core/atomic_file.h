// Writing an output file so that it is either whole or absent: the bytes go to a temporary name
// in the same folder, which is renamed onto the final name only after a successful close.
#pragma once

#include <cstdio>
#include <string>
#include <string_view>

namespace gtr {

// Throws gtr::InputError naming `path` when the folder does not exist, is not writable, or the
// disk fills up; the temporary file is removed in every case.
void write_file_atomically(const std::string& path, std::string_view contents);

// The same a piece at a time, for an output too large to hold: write() appends, commit() renames
// the temporary onto `path`; destroyed uncommitted (an exception on the way), the temporary is
// removed. Throws what write_file_atomically throws.
class AtomicFileWriter {
 public:
  explicit AtomicFileWriter(std::string path);
  ~AtomicFileWriter();
  AtomicFileWriter(const AtomicFileWriter&) = delete;
  AtomicFileWriter& operator=(const AtomicFileWriter&) = delete;
  void write(std::string_view bytes);
  void commit();

 private:
  void fail(const char* what, int err);
  std::string path_, tmp_;
  std::FILE* file_ = nullptr;
};

// Throws the same InputError write_file_atomically would for a missing folder or a directory in
// the way, so a command can refuse an unwritable output before it does the work.
void check_output_path(const std::string& path);

// A temporary name beside `path` (same folder, so rename is atomic), unique to this process.
std::string temporary_name_for(const std::string& path);

// Temporaries in flight, so the app's SIGINT/SIGTERM handler can remove them and an interrupted
// write leaves nothing behind. Register before creating, unregister after renaming.
void register_temporary(const std::string& path);
void unregister_temporary(const std::string& path);
// Unlinks every registered temporary; async-signal-safe (no allocation, no locks).
void remove_temporaries_from_signal_handler();

}  // namespace gtr
