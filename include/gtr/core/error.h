// Errors for bad input. Parsers and command front ends throw InputError; nothing on the audio
// thread ever throws (see synth/ headers).
#pragma once

#include <cstddef>
#include <stdexcept>
#include <string>

namespace gtr {

// A problem in something the user gave us: a file, an option value. what() is one line that names
// the source and, where known, the byte offset or line, e.g. "song.mid: byte 1234: bad chunk".
class InputError : public std::runtime_error {
 public:
  explicit InputError(const std::string& message) : std::runtime_error(message) {}
  static InputError at_byte(const std::string& source, std::size_t offset, const std::string& what) {
    return InputError(source + ": byte " + std::to_string(offset) + ": " + what);
  }
  static InputError at_line(const std::string& source, std::size_t line, const std::string& what) {
    return InputError(source + ": line " + std::to_string(line) + ": " + what);
  }
};

}  // namespace gtr
