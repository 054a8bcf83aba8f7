// Text from files whose encoding nobody states (MIDI meta events, tab headers, XML without a
// declaration): turned into valid UTF-8 once, by the reader, so that every writer (JSON, MusicXML,
// tab headers, the HUD, the report) can rely on it. Plain functions, any thread.
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>

namespace gtr::text {

enum class Encoding {
  kUtf8,         // the bytes were valid UTF-8 (or plain ASCII)
  kWindows1252,  // Latin-1 with Windows' 0x80..0x9F punctuation: the fallback, it reads any byte
  kShiftJis,     // Japanese
  kWindows1251,  // Cyrillic
  kBig5,         // traditional Chinese
};
const char* encoding_name(Encoding e);

struct Decoded {
  std::string utf8;  // valid UTF-8; C0 controls other than tab, LF and CR became spaces
  Encoding encoding = Encoding::kUtf8;
};

// Length of the longest well-formed UTF-8 prefix: the offset of the first bad byte.
std::size_t valid_utf8_prefix(std::string_view bytes);

// True for well-formed UTF-8 only: no overlong forms, no surrogates, nothing above U+10FFFF.
bool is_valid_utf8(std::string_view bytes);

// Valid UTF-8 is kept as it is (less a leading byte-order mark). Otherwise the legacy encodings
// are weighed: Windows-1252 unless the bytes are implausible as Latin-1 text (bytes no Latin-1
// writer produces, such as Windows-1252's unused 0x81, or three non-ASCII bytes in a row) and
// decode cleanly as one of the others: Windows-1251 when every non-ASCII byte is a Cyrillic letter,
// else Shift-JIS with at least one double-byte character, else Big5. "M\xe9todo" is valid
// Shift-JIS too (E9 74 is a kanji), but plausible Latin-1, so it reads "Método".
Decoded decode(std::string_view bytes);

// Converts from an encoding named by the file itself (an XML declaration's "ISO-8859-1",
// "Shift_JIS", "UTF-16"...) through iconv; nullopt when the name is unknown or the bytes are not
// valid in it. "UTF-16" without a byte-order mark is read big-endian, as XML says.
std::optional<std::string> convert_from(std::string_view bytes, const std::string& encoding);

// One line of display text: decoded as above, tabs and line breaks turned into single spaces,
// trimmed of spaces and NULs at both ends.
std::string single_line(std::string_view bytes);

// At most `max_bytes` bytes of valid UTF-8 `s`, cut at a character boundary.
std::string truncate_utf8(std::string_view s, std::size_t max_bytes);

// `s` with every ill-formed byte replaced by U+FFFD: for text that should be UTF-8 already (file
// names, strings built by callers of the library) on its way into a writer.
std::string valid_utf8(std::string_view s);

}  // namespace gtr::text
