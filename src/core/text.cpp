#include "gtr/core/text.h"

#include <iconv.h>

#include <array>
#include <cerrno>
#include <cstdint>

namespace gtr::text {
namespace {

// Length of the well-formed UTF-8 sequence at s[i], or 0 (RFC 3629 table: no overlongs, no
// surrogates, at most U+10FFFF).
std::size_t utf8_length(std::string_view s, std::size_t i) {
  const auto b = [&](std::size_t k) { return static_cast<unsigned char>(s[k]); };
  const unsigned c = b(i);
  if (c < 0x80) return 1;
  std::size_t n = 0;
  unsigned lo = 0x80, hi = 0xBF;  // range of the second byte
  if (c >= 0xC2 && c <= 0xDF)
    n = 2;
  else if (c == 0xE0)
    n = 3, lo = 0xA0;
  else if (c == 0xED)
    n = 3, hi = 0x9F;
  else if (c >= 0xE1 && c <= 0xEF)
    n = 3;
  else if (c == 0xF0)
    n = 4, lo = 0x90;
  else if (c == 0xF4)
    n = 4, hi = 0x8F;
  else if (c >= 0xF1 && c <= 0xF3)
    n = 4;
  else
    return 0;
  if (i + n > s.size()) return 0;
  if (b(i + 1) < lo || b(i + 1) > hi) return 0;
  for (std::size_t k = 2; k < n; ++k)
    if (b(i + k) < 0x80 || b(i + k) > 0xBF) return 0;
  return n;
}

void append_utf8(std::string& out, std::uint32_t cp) {
  if (cp < 0x80) {
    out += static_cast<char>(cp);
  } else if (cp < 0x800) {
    out += static_cast<char>(0xC0 | (cp >> 6));
    out += static_cast<char>(0x80 | (cp & 0x3F));
  } else {
    out += static_cast<char>(0xE0 | (cp >> 12));
    out += static_cast<char>(0x80 | ((cp >> 6) & 0x3F));
    out += static_cast<char>(0x80 | (cp & 0x3F));
  }
}

constexpr std::uint32_t kReplacement = 0xFFFD;

// Windows-1252's 0x80..0x9F; 0 where the code page leaves the byte unused.
constexpr std::array<std::uint16_t, 32> kCp1252High = {0x20AC, 0,      0x201A, 0x0192, 0x201E, 0x2026, 0x2020, 0x2021,
                                                       0x02C6, 0x2030, 0x0160, 0x2039, 0x0152, 0,      0x017D, 0,
                                                       0,      0x2018, 0x2019, 0x201C, 0x201D, 0x2022, 0x2013, 0x2014,
                                                       0x02DC, 0x2122, 0x0161, 0x203A, 0x0153, 0,      0x017E, 0x0178};

std::string from_cp1252(std::string_view s) {
  std::string out;
  for (char ch : s) {
    const auto c = static_cast<unsigned char>(ch);
    if (c < 0x80)
      out += ch;
    else if (c < 0xA0)
      append_utf8(out, kCp1252High[c - 0x80] ? kCp1252High[c - 0x80] : kReplacement);
    else
      append_utf8(out, c);  // Latin-1
  }
  return out;
}

// A byte a Latin-1 / Windows-1252 text plausibly holds: a letter, or punctuation people type.
// Not the rarer 0x80..0x9F signs (‚ ƒ „ † ‡ ˆ ‰ ‹ ˜ ›) nor the unused bytes: those are where
// Shift-JIS puts its kana and punctuation lead bytes.
bool latin1_plausible_byte(unsigned c) {
  if (c >= 0xA0) return true;
  switch (c) {
    case 0x80:
    case 0x85:
    case 0x8A:
    case 0x8C:
    case 0x8E:
    case 0x91:
    case 0x92:
    case 0x93:
    case 0x94:
    case 0x95:
    case 0x96:
    case 0x97:
    case 0x99:
    case 0x9A:
    case 0x9C:
    case 0x9E:
    case 0x9F:
      return true;
    default:
      return false;
  }
}

// Latin-1 text puts its accented letters among ASCII ones; three non-ASCII bytes in a row are
// the mark of a multi-byte or non-Latin script.
bool plausible_latin1(std::string_view s) {
  int run = 0;
  for (char ch : s) {
    const auto c = static_cast<unsigned char>(ch);
    if (c < 0x80) {
      run = 0;
      continue;
    }
    if (!latin1_plausible_byte(c) || ++run >= 3) return false;
  }
  return true;
}

// Every non-ASCII byte a Windows-1251 Cyrillic letter (А..я, Ё, ё).
bool cyrillic_letters_only(std::string_view s) {
  for (char ch : s) {
    const auto c = static_cast<unsigned char>(ch);
    if (c >= 0x80 && c < 0xC0 && c != 0xA8 && c != 0xB8) return false;
  }
  return true;
}

// Valid Shift-JIS (JIS X 0208 lead bytes 81..9F, E0..EF) holding a double-byte character.
bool shift_jis_with_double_byte(std::string_view s) {
  bool double_byte = false;
  for (std::size_t i = 0; i < s.size(); ++i) {
    const auto c = static_cast<unsigned char>(s[i]);
    if (c < 0x80 || (c >= 0xA1 && c <= 0xDF)) continue;  // ASCII, half-width katakana
    if (!((c >= 0x81 && c <= 0x9F) || (c >= 0xE0 && c <= 0xEF)) || i + 1 >= s.size()) return false;
    const auto t = static_cast<unsigned char>(s[++i]);
    if (t < 0x40 || t == 0x7F || t > 0xFC) return false;
    double_byte = true;
  }
  return double_byte;
}

std::optional<std::string> iconv_to_utf8(std::string_view bytes, const char* from) {
  iconv_t cd = iconv_open("UTF-8", from);
  if (cd == reinterpret_cast<iconv_t>(-1)) return std::nullopt;
  std::string out;
  std::array<char, 1024> buffer{};
  char* in = const_cast<char*>(bytes.data());  // iconv's signature; it does not write the input
  std::size_t in_left = bytes.size();
  bool ok = true;
  while (in_left > 0) {
    char* o = buffer.data();
    std::size_t o_left = buffer.size();
    const std::size_t r = iconv(cd, &in, &in_left, &o, &o_left);
    out.append(buffer.data(), buffer.size() - o_left);
    if (r == static_cast<std::size_t>(-1) && errno != E2BIG) {
      ok = false;  // EILSEQ or EINVAL: not valid in this encoding
      break;
    }
  }
  iconv_close(cd);
  if (!ok || !is_valid_utf8(out)) return std::nullopt;
  return out;
}

// C0 controls other than tab, LF and CR (and DEL) carry nothing readable and are not allowed in
// XML 1.0: they become spaces. U+FFFE and U+FFFF (not characters, refused by XML) become U+FFFD.
std::string clean(std::string_view utf8) {
  std::string out;
  out.reserve(utf8.size());
  std::size_t i = 0;
  if (utf8.substr(0, 3) == "\xEF\xBB\xBF") i = 3;  // byte-order mark
  for (; i < utf8.size(); ++i) {
    const auto c = static_cast<unsigned char>(utf8[i]);
    if (c == 0xEF && i + 2 < utf8.size() && static_cast<unsigned char>(utf8[i + 1]) == 0xBF &&
        (static_cast<unsigned char>(utf8[i + 2]) & 0xFE) == 0xBE) {
      append_utf8(out, kReplacement);
      i += 2;
    } else if ((c < 0x20 && c != '\t' && c != '\n' && c != '\r') || c == 0x7F) {
      out += ' ';
    } else {
      out += static_cast<char>(c);
    }
  }
  return out;
}

}  // namespace

const char* encoding_name(Encoding e) {
  switch (e) {
    case Encoding::kUtf8:
      return "UTF-8";
    case Encoding::kWindows1252:
      return "Windows-1252";
    case Encoding::kShiftJis:
      return "Shift-JIS";
    case Encoding::kWindows1251:
      return "Windows-1251";
    case Encoding::kBig5:
      return "Big5";
  }
  return "?";
}

std::size_t valid_utf8_prefix(std::string_view bytes) {
  std::size_t i = 0;
  while (i < bytes.size()) {
    const std::size_t n = utf8_length(bytes, i);
    if (n == 0) break;
    i += n;
  }
  return i;
}

bool is_valid_utf8(std::string_view bytes) { return valid_utf8_prefix(bytes) == bytes.size(); }

Decoded decode(std::string_view bytes) {
  if (is_valid_utf8(bytes)) return {clean(bytes), Encoding::kUtf8};
  if (!plausible_latin1(bytes)) {
    if (cyrillic_letters_only(bytes))
      if (auto s = iconv_to_utf8(bytes, "CP1251")) return {clean(*s), Encoding::kWindows1251};
    if (shift_jis_with_double_byte(bytes))
      if (auto s = iconv_to_utf8(bytes, "SHIFT_JIS")) return {clean(*s), Encoding::kShiftJis};
    if (auto s = iconv_to_utf8(bytes, "BIG5")) return {clean(*s), Encoding::kBig5};
  }
  return {clean(from_cp1252(bytes)), Encoding::kWindows1252};
}

std::optional<std::string> convert_from(std::string_view bytes, const std::string& encoding) {
  std::string name;
  for (char c : encoding) name += static_cast<char>(c >= 'a' && c <= 'z' ? c - 'a' + 'A' : c);
  if (name == "UTF-8" || name == "UTF8") {
    if (!is_valid_utf8(bytes)) return std::nullopt;
    return clean(bytes);
  }
  // XML names Windows-1252 as ISO-8859-1 as often as not; the web reads the one as the other.
  if (name == "ISO-8859-1" || name == "LATIN1" || name == "ISO_8859-1" || name == "WINDOWS-1252" || name == "CP1252" ||
      name == "US-ASCII" || name == "ASCII")
    return clean(from_cp1252(bytes));
  if (name == "UTF-16" && bytes.size() >= 2) {
    const auto b0 = static_cast<unsigned char>(bytes[0]), b1 = static_cast<unsigned char>(bytes[1]);
    if (b0 == 0xFF && b1 == 0xFE)
      name = "UTF-16LE", bytes.remove_prefix(2);
    else if (b0 == 0xFE && b1 == 0xFF)
      name = "UTF-16BE", bytes.remove_prefix(2);
    else
      name = "UTF-16BE";
  }
  auto s = iconv_to_utf8(bytes, name.c_str());
  if (!s) return std::nullopt;
  return clean(*s);
}

std::string single_line(std::string_view bytes) {
  const std::string utf8 = decode(bytes).utf8;
  std::string out;
  bool space = false;
  for (char c : utf8) {
    if (c == ' ' || c == '\t' || c == '\n' || c == '\r') {
      space = true;
      continue;
    }
    if (space && !out.empty()) out += ' ';
    space = false;
    out += c;
  }
  return out;
}

std::string truncate_utf8(std::string_view s, std::size_t max_bytes) {
  std::size_t end = 0;
  while (end < s.size()) {
    std::size_t n = utf8_length(s, end);
    if (n == 0) n = 1;
    if (end + n > max_bytes) break;
    end += n;
  }
  return std::string(s.substr(0, end));
}

std::string valid_utf8(std::string_view s) {
  if (is_valid_utf8(s)) return std::string(s);
  std::string out;
  for (std::size_t i = 0; i < s.size();) {
    const std::size_t n = utf8_length(s, i);
    if (n == 0) {
      append_utf8(out, kReplacement);
      ++i;
    } else {
      out.append(s.substr(i, n));
      i += n;
    }
  }
  return out;
}

}  // namespace gtr::text
