#include "xml_dom.h"

#include <cctype>
#include <cstdint>

#include "gtr/core/error.h"

namespace gtr::tabs::xml {

namespace {

constexpr int kMaxDepth = 200;  // deeper nesting is not MusicXML; refuse rather than overflow the stack

class Parser {
 public:
  Parser(std::string_view text, const std::string& source) : t_(text), source_(source) {}

  Node document() {
    skip_misc();
    if (at_end() || t_[i_] != '<') fail("expected the root element");
    Node root = element(0);
    skip_misc();
    if (!at_end()) fail("text after the root element");
    return root;
  }

 private:
  std::string_view t_;
  const std::string& source_;
  std::size_t i_ = 0, line_ = 1;

  bool at_end() const { return i_ >= t_.size(); }
  [[noreturn]] void fail(const std::string& what) const { throw InputError::at_line(source_, line_, what); }
  void advance(std::size_t n = 1) {
    for (std::size_t k = 0; k < n && i_ < t_.size(); ++k, ++i_)
      if (t_[i_] == '\n') ++line_;
  }
  bool starts(std::string_view s) const { return t_.substr(i_, s.size()) == s; }
  void skip_until(std::string_view end, const char* what) {
    std::size_t p = t_.find(end, i_);
    if (p == std::string_view::npos) fail(std::string("unterminated ") + what);
    advance(p + end.size() - i_);
  }
  void skip_space() {
    while (!at_end() && std::isspace(static_cast<unsigned char>(t_[i_]))) advance();
  }
  // Prolog, comments, processing instructions, DOCTYPE, white space.
  void skip_misc() {
    for (;;) {
      skip_space();
      if (starts("<?"))
        skip_until("?>", "processing instruction");
      else if (starts("<!--"))
        skip_until("-->", "comment");
      else if (starts("<!DOCTYPE")) {
        int depth = 0;
        while (!at_end()) {
          char c = t_[i_];
          advance();
          if (c == '[')
            ++depth;
          else if (c == ']')
            --depth;
          else if (c == '>' && depth <= 0)
            break;
        }
      } else if (!at_end() && t_[i_] == '\0') {
        fail("binary data (a NUL byte)");
      } else {
        return;
      }
    }
  }
  static bool name_char(char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_' || c == ':' || c == '.' ||
           static_cast<unsigned char>(c) >= 0x80;
  }
  std::string name() {
    std::size_t b = i_;
    while (!at_end() && name_char(t_[i_])) advance();
    if (b == i_) fail("expected a name");
    return std::string(t_.substr(b, i_ - b));
  }
  void append_utf8(std::string& out, std::uint32_t cp) {
    if (cp < 0x80)
      out += static_cast<char>(cp);
    else if (cp < 0x800)
      out += static_cast<char>(0xC0 | (cp >> 6)), out += static_cast<char>(0x80 | (cp & 0x3F));
    else if (cp < 0x10000)
      out += static_cast<char>(0xE0 | (cp >> 12)), out += static_cast<char>(0x80 | ((cp >> 6) & 0x3F)),
          out += static_cast<char>(0x80 | (cp & 0x3F));
    else
      out += static_cast<char>(0xF0 | (cp >> 18)), out += static_cast<char>(0x80 | ((cp >> 12) & 0x3F)),
          out += static_cast<char>(0x80 | ((cp >> 6) & 0x3F)), out += static_cast<char>(0x80 | (cp & 0x3F));
  }
  void entity(std::string& out) {
    std::size_t semi = t_.find(';', i_);
    if (semi == std::string_view::npos || semi - i_ > 12) fail("bad entity reference");
    std::string_view e = t_.substr(i_ + 1, semi - i_ - 1);
    if (e == "lt")
      out += '<';
    else if (e == "gt")
      out += '>';
    else if (e == "amp")
      out += '&';
    else if (e == "quot")
      out += '"';
    else if (e == "apos")
      out += '\'';
    else if (e.size() >= 2 && e[0] == '#') {
      std::uint32_t cp = 0;
      bool hex = e[1] == 'x' || e[1] == 'X';
      std::size_t k = hex ? 2 : 1;
      if (k >= e.size()) fail("bad character reference");
      for (; k < e.size(); ++k) {
        char c = e[k];
        int d = std::isdigit(static_cast<unsigned char>(c))           ? c - '0'
                : hex && std::isxdigit(static_cast<unsigned char>(c)) ? std::tolower(c) - 'a' + 10
                                                                      : -1;
        if (d < 0) fail("bad character reference");
        cp = cp * (hex ? 16 : 10) + static_cast<std::uint32_t>(d);
        if (cp > 0x10FFFF) fail("bad character reference");
      }
      // XML 1.0's Char: no NUL or other C0 control, no surrogate, not U+FFFE/U+FFFF.
      if ((cp < 0x20 && cp != 0x9 && cp != 0xA && cp != 0xD) || (cp >= 0xD800 && cp <= 0xDFFF) || cp == 0xFFFE ||
          cp == 0xFFFF)
        fail("character reference to a code point XML does not allow");
      append_utf8(out, cp);
    } else {
      fail("unknown entity '&" + std::string(e) + ";'");
    }
    advance(semi + 1 - i_);
  }
  Node element(int depth) {
    if (depth > kMaxDepth) fail("elements nested too deeply");
    Node n;
    n.line = line_;
    advance();  // '<'
    n.name = name();
    for (;;) {
      skip_space();
      if (at_end()) fail("unterminated start tag <" + n.name + ">");
      if (starts("/>")) {
        advance(2);
        return n;
      }
      if (t_[i_] == '>') {
        advance();
        break;
      }
      std::string key = name();
      skip_space();
      if (at_end() || t_[i_] != '=') fail("expected '=' after attribute " + key);
      advance();
      skip_space();
      if (at_end() || (t_[i_] != '"' && t_[i_] != '\'')) fail("expected a quoted value for attribute " + key);
      char q = t_[i_];
      advance();
      std::string value;
      while (!at_end() && t_[i_] != q) {
        if (t_[i_] == '&')
          entity(value);
        else if (t_[i_] == '<')
          fail("'<' inside attribute " + key);
        else
          value += t_[i_], advance();
      }
      if (at_end()) fail("unterminated attribute " + key);
      advance();
      n.attributes.push_back({key, value});
    }
    // Content.
    for (;;) {
      if (at_end()) fail("element <" + n.name + "> is not closed");
      char c = t_[i_];
      if (c == '\0') fail("binary data (a NUL byte)");
      if (c == '<') {
        if (starts("</")) {
          advance(2);
          std::string end = name();
          if (end != n.name) fail("</" + end + "> closes <" + n.name + ">");
          skip_space();
          if (at_end() || t_[i_] != '>') fail("expected '>'");
          advance();
          return n;
        }
        if (starts("<!--"))
          skip_until("-->", "comment");
        else if (starts("<?"))
          skip_until("?>", "processing instruction");
        else if (starts("<![CDATA[")) {
          std::size_t p = t_.find("]]>", i_);
          if (p == std::string_view::npos) fail("unterminated CDATA");
          n.text += std::string(t_.substr(i_ + 9, p - i_ - 9));
          advance(p + 3 - i_);
        } else {
          n.children.push_back(element(depth + 1));
        }
      } else if (c == '&') {
        entity(n.text);
      } else {
        n.text += c;
        advance();
      }
    }
  }
};

}  // namespace

Node parse(std::string_view text, const std::string& source) {
  // A UTF-8 byte order mark is allowed before the prolog.
  if (text.substr(0, 3) == "\xEF\xBB\xBF") text.remove_prefix(3);
  Parser p(text, source);
  return p.document();
}

}  // namespace gtr::tabs::xml
