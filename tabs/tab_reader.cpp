#include "gtr/tabs/tab_reader.h"

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <cstring>
#include <fstream>
#include <iterator>
#include <map>
#include <regex>
#include <sstream>

#include "gtr/core/error.h"
#include "gtr/core/text.h"

namespace gtr::tabs {

namespace {

bool is_digit(char c) { return c >= '0' && c <= '9'; }
bool is_alpha(char c) { return std::isalpha(static_cast<unsigned char>(c)) != 0; }
char lower(char c) { return static_cast<char>(std::tolower(static_cast<unsigned char>(c))); }
std::string lower(std::string_view s) {
  std::string out(s);
  for (char& c : out) c = lower(c);
  return out;
}
std::string trim(std::string_view s) {
  std::size_t a = 0, b = s.size();
  while (a < b && std::isspace(static_cast<unsigned char>(s[a]))) ++a;
  while (b > a && std::isspace(static_cast<unsigned char>(s[b - 1]))) --b;
  return std::string(s.substr(a, b - a));
}

// One line of the file, tabs expanded to 8-column stops so that columns line up as shown.
struct Line {
  std::string text;
  std::size_t number = 0;  // 1-based
};

std::vector<Line> split_lines(std::string_view text, const std::string& source) {
  std::vector<Line> lines;
  std::string cur;
  std::size_t number = 1;
  for (std::size_t i = 0; i <= text.size(); ++i) {
    char c = i < text.size() ? text[i] : '\n';
    if (c == '\0') throw InputError::at_line(source, number, "binary data (a NUL byte), not a text tab");
    if (c == '\r') {
      if (i + 1 < text.size() && text[i + 1] == '\n') continue;
      c = '\n';
    }
    if (c == '\n') {
      if (i < text.size() || !cur.empty()) lines.push_back({cur, number});
      cur.clear();
      ++number;
    } else if (c == '\t') {
      do cur += ' ';
      while (cur.size() % 8 != 0);
    } else {
      cur += c;
    }
  }
  return lines;
}

// A line that may be one string of a system.
struct StaffLine {
  bool labelled = false;
  std::string label;       // "e", "B", "D#" ...
  std::size_t origin = 0;  // raw column that counts as column 0 (the label letter, or 0)
  std::size_t begin = 0;   // raw index where the staff body begins
  std::size_t end = 0;     // raw index one past the body
};

bool is_label_token(std::string_view t) {
  if (t.empty() || t.size() > 2) return false;
  char c = static_cast<char>(std::toupper(static_cast<unsigned char>(t[0])));
  if (c < 'A' || c > 'H') return false;
  return t.size() == 1 || t[1] == '#' || t[1] == 'b';
}

std::optional<StaffLine> classify(const std::string& s) {
  std::size_t b = s.find_first_of("-|");
  if (b == std::string::npos) return std::nullopt;
  StaffLine st;
  // The label: the prefix's last token, with ':' or spaces between it and the staff.
  std::size_t p = b;
  while (p > 0 && (s[p - 1] == ' ' || s[p - 1] == ':' || s[p - 1] == '*')) --p;
  std::size_t q = p;
  while (q > 0 && (std::isalnum(static_cast<unsigned char>(s[q - 1])) || s[q - 1] == '#')) --q;
  std::string token = s.substr(q, p - q);
  const std::string prefix = trim(s.substr(0, b));
  // Repeat dots written before the staff ("*----", "o----") are part of an unlabelled line.
  bool prefix_blank = prefix.find_first_not_of("*o.:") == std::string::npos;
  if (prefix_blank) {
    st.origin = 0;
    st.begin = prefix.empty() ? b : s.find_first_not_of(' ');
  } else if (is_label_token(token) && (q == 0 || !is_alpha(s[q - 1]))) {
    st.labelled = true;
    st.label = token;
    st.origin = q;
    st.begin = b;
  } else if (p == b && s.find_first_not_of(' ') < b &&
             s.substr(s.find_first_not_of(' '), b - s.find_first_not_of(' '))
                     .find_first_not_of("0123456789()<>*o.:hpbx/\\~") == std::string::npos) {
    st.origin = 0;  // an unlabelled line that starts with a fret: "3---", "(2)---"
    st.begin = s.find_first_not_of(' ');
  } else {
    return std::nullopt;
  }
  // The body ends at its last dash or bar line (and a fret or mark glued to it); text after that
  // is a comment ("|---0---|  to bar 17"). Gaps and words inside ("|---|  or  |---|") stay.
  std::size_t e = s.find_last_of("-|=");
  if (e == std::string::npos || e < st.begin) return std::nullopt;
  ++e;
  while (e < s.size() && s[e] != ' ' && !is_alpha(s[e])) ++e;
  while (e > st.begin && s[e - 1] == ' ') --e;
  st.end = e;
  std::size_t len = e - st.begin, dashes = 0, letters = 0, digits = 0;
  for (std::size_t i = st.begin; i < e; ++i) {
    char c = s[i];
    // "1ac2": an acciaccatura (grace note) mark between frets, not words.
    if (c == 'a' && i + 1 < e && s[i + 1] == 'c' &&
        ((i > st.begin && is_digit(s[i - 1])) || (i + 2 < e && is_digit(s[i + 2])))) {
      ++i;
      continue;
    }
    if (c == '-' || c == '=' || c == '~')
      ++dashes;
    else if (is_digit(c))
      ++digits;
    else if (is_alpha(c) && !std::strchr("hpbsrvtgxXHPo", c))
      ++letters;
  }
  if (dashes < (st.labelled ? 2u : 3u) || dashes * 5 < len) return std::nullopt;
  if (letters * 4 > len) return std::nullopt;
  (void)digits;
  return st;
}

// A digit run inside a staff line that is a note (or several, for tremolo).
struct Run {
  std::size_t col = 0;  // relative to the line's origin
  std::string digits;
};

struct RawNote {
  int string = 1;
  int fret = 0;
  long col = 0;   // first character, relative to the system's origin
  long last = 0;  // last character
  int finger = -1;
};

std::vector<Run> digit_runs(const std::string& s, const StaffLine& st) {
  std::vector<Run> runs;
  bool in_angle = false;
  for (std::size_t i = st.begin; i < st.end;) {
    char c = s[i];
    if (c == '<') in_angle = true;
    if (c == '>') in_angle = false;
    if (!is_digit(c)) {
      ++i;
      continue;
    }
    std::size_t j = i;
    while (j < st.end && is_digit(s[j])) ++j;
    char prev = i > st.begin ? s[i - 1] : ' ';
    char prev2 = i > st.begin + 1 ? s[i - 2] : ' ';
    char next = j < st.end ? s[j] : ' ';
    bool skip = in_angle || next == '>';
    if (prev == 'x' || prev == 'X') skip = true;  // dead note x or repeat count x2
    if (next == 'x' || next == 'X') skip = skip || (j + 1 >= st.end || !is_digit(s[j + 1]));  // "2x"
    // The target of a bend: 7b9, 7b(9).
    if (prev == 'b' && (is_digit(prev2) || prev2 == ')')) skip = true;
    if (prev == '(' && prev2 == 'b') skip = true;
    // A number standing alone among words ("Dal Segno ... at measure 1").
    if (prev == ' ' && (next == ' ' || j >= st.end)) skip = true;
    // An ordinal inside a line ("2nd"); letters before a fret are marks ("3ac2": a grace note).
    if (j + 2 <= st.end) {
      std::string suffix = lower(s.substr(j, 2));
      bool word_after = j + 2 < st.end && is_alpha(s[j + 2]);
      if ((suffix == "st" || suffix == "nd" || suffix == "rd" || suffix == "th") && !word_after) skip = true;
    }
    if (!skip) runs.push_back({i - st.origin, s.substr(i, j - i)});
    i = j;
  }
  return runs;
}

// Splits a digit run into frets (see the header).
std::vector<std::pair<int, std::size_t>> split_run(const std::string& d, bool two_digit_piece) {
  std::vector<std::pair<int, std::size_t>> out;  // fret, offset
  if (d.size() == 1) return {{d[0] - '0', 0}};
  if (d.size() == 2) {
    int v = (d[0] - '0') * 10 + (d[1] - '0');
    if (v <= 24 && d[0] != '0') return {{v, 0}};
    return {{d[0] - '0', 0}, {d[1] - '0', 1}};
  }
  bool same = std::all_of(d.begin(), d.end(), [&](char c) { return c == d[0]; });
  if (!same && two_digit_piece) {
    for (std::size_t i = 0; i < d.size();) {
      if (i + 1 < d.size() && d[i] != '0') {
        int v = (d[i] - '0') * 10 + (d[i + 1] - '0');
        if (v >= 10 && v <= 24) {
          out.push_back({v, i});
          i += 2;
          continue;
        }
      }
      out.push_back({d[i] - '0', i});
      ++i;
    }
    return out;
  }
  for (std::size_t i = 0; i < d.size(); ++i) out.push_back({d[i] - '0', i});
  return out;
}

struct System {
  std::array<std::size_t, kStrings> line{};  // indexes into the lines vector
  std::array<StaffLine, kStrings> staff{};
};

// How well six lines line up: equal body ends and bar lines in the same columns.
int alignment_score(const std::vector<Line>& lines, const std::vector<StaffLine>& st, std::size_t first,
                    std::size_t run_begin) {
  std::map<long, int> ends, bars;
  for (std::size_t k = 0; k < kStrings; ++k) {
    const StaffLine& s = st[first + k - run_begin];
    const std::string& t = lines[first + k].text;
    ends[static_cast<long>(s.end) - static_cast<long>(s.origin)]++;
    for (std::size_t i = s.begin; i < s.end; ++i)
      if (t[i] == '|') bars[static_cast<long>(i) - static_cast<long>(s.origin)]++;
  }
  int score = 0;
  for (auto& [k, n] : ends) score = std::max(score, n * 4);
  for (auto& [k, n] : bars)
    if (n == kStrings) score += 2;
  for (std::size_t k = 0; k < kStrings; ++k) score += st[first + k - run_begin].labelled ? 3 : 0;
  return score;
}

struct Event {
  std::vector<RawNote> notes;
  long col = 0, last = 0;
  std::size_t system = 0;
  std::size_t line_number = 0;  // of the system's first line, for errors
  double beats = -1;            // from a rhythm line, -1 = none
};

double rhythm_letter_beats(std::string_view tok) {
  if (tok.empty()) return -1;
  double b = -1;
  switch (tok[0]) {
    case 'W':
      b = 4;
      break;
    case 'H':
      b = 2;
      break;
    case 'Q':
      b = 1;
      break;
    case 'E':
      b = 0.5;
      break;
    case 'S':
      b = 0.25;
      break;
    case 'T':
      b = 0.125;
      break;
    default:
      return -1;
  }
  double add = b / 2;
  for (std::size_t i = 1; i < tok.size(); ++i) {
    if (tok[i] != '.') return -1;
    b += add;
    add /= 2;
  }
  return b;
}

// A ClassTab rhythm line: letters W H Q E S T (with dots), measure numbers and bar marks only.
// Returns (column relative to origin, beats) pairs, or nothing.
std::optional<std::vector<std::pair<long, double>>> rhythm_line(const std::string& s, std::size_t origin) {
  std::vector<std::pair<long, double>> out;
  for (std::size_t i = 0; i < s.size();) {
    if (s[i] == ' ') {
      ++i;
      continue;
    }
    std::size_t j = i;
    while (j < s.size() && s[j] != ' ') ++j;
    std::string_view tok(s.data() + i, j - i);
    double b = rhythm_letter_beats(tok);
    if (b > 0)
      out.push_back({static_cast<long>(i) - static_cast<long>(origin), b});
    else if (!(std::all_of(tok.begin(), tok.end(), is_digit) || tok == "|"))
      return std::nullopt;
    i = j;
  }
  if (out.empty()) return std::nullopt;
  return out;
}

bool finger_row(const std::string& s) {
  bool any = false;
  for (std::size_t i = 0; i < s.size(); ++i) {
    char c = s[i];
    if (c == ' ') continue;
    if (c < '0' || c > '4') return false;
    if (i + 1 < s.size() && is_digit(s[i + 1])) return false;
    any = true;
  }
  return any;
}

int roman(std::string_view r) {
  int v = 0, prev = 0;
  for (auto it = r.rbegin(); it != r.rend(); ++it) {
    int d = *it == 'I' ? 1 : *it == 'V' ? 5 : *it == 'X' ? 10 : 0;
    if (d == 0) return -1;
    v += d < prev ? -d : d;
    prev = std::max(prev, d);
  }
  return v;
}

// Header facts: tuning, capo, tempo, time signature, the finger legend.
struct Header {
  std::optional<Tuning> tuning;
  int capo = 0;
  std::optional<double> quarter_bpm;
  int beats_per_bar = 0, beat_type = 0;
  bool fingers_below = false;
};

std::optional<Tuning> tuning_from_letters(std::vector<std::string> toks) {
  if (toks.size() != kStrings) return std::nullopt;
  // Written high to low ("e B G D A E") when it starts with a lower-case e and ends with E.
  if (toks.front() == "e" && toks.back() == "E") std::reverse(toks.begin(), toks.end());
  std::string joined;
  for (auto& t : toks) {
    std::string u = t;
    u[0] = static_cast<char>(std::toupper(static_cast<unsigned char>(u[0])));
    if (u[0] == 'H') u[0] = 'B';
    joined += u;
  }
  try {
    return Tuning::parse(joined);
  } catch (const InputError&) {
    return std::nullopt;
  }
}

void read_header_line(const std::string& raw, Header& h) {
  const std::string l = lower(raw);
  if (l.find("fingering") != std::string::npos && l.find("left") != std::string::npos) {
    std::size_t f = l.find("left");
    if (l.find("below", f) != std::string::npos || l.find("under", f) != std::string::npos) h.fingers_below = true;
  }
  static const std::regex capo_re(R"(capo\s*(?:on|at|:|-|=|fret|on fret)?\s*(\d+|[ivx]+)\b)", std::regex::icase);
  std::smatch m;
  if (!h.capo && std::regex_search(raw, m, capo_re)) {
    std::string v = m[1];
    for (char& ch : v) ch = static_cast<char>(std::toupper(static_cast<unsigned char>(ch)));
    int c = is_digit(v[0]) ? std::stoi(v) : roman(v);
    if (c > 0 && c <= 12) h.capo = c;
  }
  static const std::regex time_re(R"(time(?:\s*signature)?\s*[:\-=]?\s*(\d{1,2})\s*/\s*(\d{1,2}))", std::regex::icase);
  if (!h.beats_per_bar && std::regex_search(raw, m, time_re)) {
    h.beats_per_bar = std::stoi(m[1]);
    h.beat_type = std::stoi(m[2]);
  }
  static const std::regex bpm_re(R"((\d{2,3})\s*bpm|(?:tempo|mm|m\.m\.|=)\s*[:=]?\s*(\d{2,3})\b)", std::regex::icase);
  if (!h.quarter_bpm && (l.find("bpm") != std::string::npos || l.find("tempo") != std::string::npos) &&
      std::regex_search(raw, m, bpm_re)) {
    double v = std::stod(m[1].matched ? m[1].str() : m[2].str());
    if (l.find("eighth") != std::string::npos || l.find("quaver") != std::string::npos)
      v /= 2;
    else if (l.find("dotted") != std::string::npos)
      v *= 1.5;
    else if (l.find("half") != std::string::npos)
      v *= 2;
    if (v >= 20 && v <= 400) h.quarter_bpm = v;
  }
  if (!h.tuning) {
    std::size_t t = l.find("tuning");
    if (t != std::string::npos) {
      std::string rest = raw.substr(t + 6);
      std::string lrest = lower(rest);
      if (lrest.find("drop d") != std::string::npos) {
        Tuning tu;
        tu.open_pitch[5] = 38;
        h.tuning = tu;
      } else {
        // Leading note-name tokens: "E A D G B E", "DADGBE", "D-A-D-G-B-E".
        std::vector<std::string> toks;
        std::size_t i = 0;
        while (i < rest.size() &&
               (rest[i] == ':' || rest[i] == ' ' || rest[i] == '-' || rest[i] == '=' || rest[i] == '('))
          ++i;
        while (i < rest.size()) {
          char c = static_cast<char>(std::toupper(static_cast<unsigned char>(rest[i])));
          if (c >= 'A' && c <= 'H') {
            std::string tok(1, rest[i]);
            ++i;
            if (i < rest.size() &&
                (rest[i] == '#' ||
                 (rest[i] == 'b' && (i + 1 >= rest.size() || !is_alpha(rest[i + 1]) || toks.size() < 5)))) {
              // 'b' after a letter is a flat only when six letters are still to come; keep it simple:
              if (rest[i] == '#') tok += rest[i++];
            }
            toks.push_back(tok);
            if (i < rest.size() && is_digit(rest[i])) ++i;  // octave digit
          } else if (rest[i] == ' ' || rest[i] == '-' || rest[i] == ',') {
            ++i;
          } else {
            break;
          }
          if (i < rest.size() && is_alpha(rest[i]) && toks.size() >= kStrings) break;
        }
        if (toks.size() >= kStrings) toks.resize(kStrings);
        h.tuning = tuning_from_letters(toks);
      }
    }
  }
  if (l.find("drop d") != std::string::npos && !h.tuning) {
    Tuning tu;
    tu.open_pitch[5] = 38;
    h.tuning = tu;
  }
  // "6=D", "(6) = D", "6th string to D", "6th = D".
  static const std::regex string_re(
      R"(\(?([1-6])\)?(?:st|nd|rd|th)?(?:\s*string)?\s*(?:=|to|tuned to)\s*([A-Ga-g][#b]?)(?![a-z]))",
      std::regex::icase);
  if (std::regex_search(raw, m, string_re) &&
      (l.find("string") != std::string::npos || l.find('=') != std::string::npos)) {
    int s = std::stoi(m[1]);
    auto pitch = parse_note_name(m[2].str() + "4");
    if (pitch) {
      Tuning tu = h.tuning.value_or(Tuning::standard());
      int std_pitch = Tuning::standard().open(s);
      int best = std_pitch, best_d = 100;
      for (int c = std_pitch - 6; c <= std_pitch + 6; ++c)
        if ((c - *pitch) % 12 == 0 && std::abs(c - std_pitch) < best_d) best = c, best_d = std::abs(c - std_pitch);
      tu.open_pitch[static_cast<std::size_t>(s - 1)] = best;
      h.tuning = tu;
    }
  }
}

}  // namespace

// A row of chord diagrams ("|-3-| |-2-| |-0-|", chord names above): every line is two or more
// short boxes side by side, each holding one fret at most. Not music to play.
bool is_chord_chart(const std::vector<Line>& lines, const System& sys) {
  std::size_t boxes = 0;
  for (std::size_t k = 0; k < kStrings; ++k) {
    const std::string& t = lines[sys.line[k]].text;
    const StaffLine& st = sys.staff[k];
    std::size_t n = 0;
    for (std::size_t i = st.begin; i < st.end;) {
      if (t[i] == ' ') {
        ++i;
        continue;
      }
      std::size_t j = t.find(' ', i);
      if (j == std::string::npos || j > st.end) j = st.end;
      const std::string box = t.substr(i, j - i);
      if (box.size() > 6 || box.front() != '|' || box.back() != '|') return false;
      if (std::count_if(box.begin(), box.end(), is_digit) > 2) return false;
      ++n;
      i = j;
    }
    if (n < 2 || (k > 0 && n != boxes)) return false;
    boxes = n;
  }
  return true;
}

namespace {

// The tab's six-line systems; lines in one, and rows of chord diagrams (line numbers) set aside.
struct Systems {
  std::vector<System> systems;
  std::vector<bool> in_system;
  std::vector<std::size_t> chord_charts;
};

// Runs of staff lines, cut into systems of six where they line up best. InputError when there is
// none to play: only chord diagrams, a run too short for six strings, or nothing like a tab.
Systems find_systems(const std::vector<Line>& lines, const std::string& source) {
  std::vector<std::optional<StaffLine>> st(lines.size());
  for (std::size_t i = 0; i < lines.size(); ++i) st[i] = classify(lines[i].text);
  Systems out;
  out.in_system.assign(lines.size(), false);
  std::optional<std::pair<std::size_t, std::size_t>> short_run;  // first run too short: line, count
  for (std::size_t i = 0; i < lines.size();) {
    if (!st[i]) {
      ++i;
      continue;
    }
    std::size_t j = i;
    std::vector<StaffLine> run;
    while (j < lines.size() && st[j]) run.push_back(*st[j++]);
    std::size_t at = i;
    while (j - at >= kStrings) {
      std::size_t best = at;
      int best_score = -1;
      for (std::size_t s = at; s + kStrings <= j && s < at + kStrings; ++s) {
        int sc = alignment_score(lines, run, s, i);
        if (sc > best_score) best = s, best_score = sc;
      }
      System sys;
      for (std::size_t k = 0; k < kStrings; ++k) {
        sys.line[k] = best + k;
        sys.staff[k] = run[best + k - i];
        out.in_system[best + k] = true;
      }
      out.systems.push_back(sys);
      at = best + kStrings;
    }
    if (j - i < kStrings && !short_run) {
      bool has_digit = false;
      for (std::size_t k = i; k < j; ++k)
        has_digit = has_digit || lines[k].text.find_first_of("0123456789", st[k]->begin) != std::string::npos;
      if (has_digit && j - i >= 3) short_run = {lines[i].number, j - i};
    }
    i = j;
  }
  std::erase_if(out.systems, [&](const System& sys) {
    if (!is_chord_chart(lines, sys)) return false;
    out.chord_charts.push_back(lines[sys.line[0]].number);
    return true;
  });
  if (out.systems.empty()) {
    if (!out.chord_charts.empty())
      throw InputError::at_line(source, out.chord_charts.front(),
                                "only chord diagrams, no six-line tab system to play");
    if (short_run)
      throw InputError::at_line(source, short_run->first,
                                std::to_string(short_run->second) + " tab lines where a system needs six strings");
    throw InputError::at_line(source, lines.empty() ? 1 : lines.front().number,
                              "no six-line tab system found (expected lines such as e|--0--3--|)");
  }
  return out;
}

// A tuning named by the first system's string labels ("D|---" on string 6), or none.
std::optional<Tuning> tuning_from_labels(const System& s0) {
  std::vector<std::string> labels;
  for (auto& s : s0.staff)
    if (s.labelled) labels.push_back(s.label);
  if (labels.size() != kStrings) return std::nullopt;
  std::string up;
  for (auto& l : labels)
    up += static_cast<char>(std::toupper(static_cast<unsigned char>(l[0] == 'h' || l[0] == 'H' ? 'B' : l[0])));
  if (up == "EBGDAE") return std::nullopt;
  std::reverse(labels.begin(), labels.end());
  for (auto& l : labels)
    if (l[0] == 'h' || l[0] == 'H') l[0] = 'B';
  return tuning_from_letters(labels);
}

// The events of one system: its notes (digit runs split into frets) grouped by column, appended.
void system_events(const std::vector<Line>& lines, const System& sys, std::size_t si,
                   const std::array<std::vector<Run>, kStrings>& runs, bool two_digit_piece,
                   std::vector<Event>& events) {
  std::vector<RawNote> notes;
  for (std::size_t k = 0; k < kStrings; ++k)
    for (auto& r : runs[k])
      for (auto [fret, off] : split_run(r.digits, two_digit_piece)) {
        long col = static_cast<long>(r.col + off);
        long width = fret >= 10 && r.digits.size() >= 2 ? 2 : 1;
        notes.push_back({static_cast<int>(k) + 1, fret, col, col + width - 1});
      }
  std::stable_sort(notes.begin(), notes.end(), [](const RawNote& a, const RawNote& b) { return a.col < b.col; });
  const std::size_t first_event = events.size();
  for (const RawNote& n : notes) {
    if (events.size() > first_event && n.col <= events.back().last) {
      Event& e = events.back();
      e.last = std::max(e.last, n.last);
      e.notes.push_back(n);
    } else {
      Event e;
      e.col = n.col;
      e.last = n.last;
      e.system = si;
      e.line_number = lines[sys.line[0]].number;
      e.notes.push_back(n);
      events.push_back(e);
    }
  }
}

// Gives events[first ..] the beats of the rhythm line's letters in their columns.
void apply_rhythm(const std::vector<std::pair<long, double>>& rhythm, std::vector<Event>& events, std::size_t first) {
  for (auto [col, beats] : rhythm) {
    Event* best = nullptr;
    long best_d = 2;
    for (std::size_t e = first; e < events.size(); ++e) {
      long d = std::abs(events[e].col - col);
      if (d < best_d) best = &events[e], best_d = d;
    }
    if (best) best->beats = beats;
  }
}

// The finger rows under a system: each event's digits there go to its fretted notes (or all its
// notes), low string first, when the counts agree.
void apply_finger_rows(const std::vector<Line>& lines, const System& sys, const std::vector<bool>& in_system,
                       std::vector<Event>& events, std::size_t first) {
  std::vector<std::size_t> rows;
  std::size_t skipped = 0;
  for (std::size_t li = sys.line[kStrings - 1] + 1; li < lines.size() && !in_system[li]; ++li) {
    const std::string& t = lines[li].text;
    if (trim(t).empty()) break;
    if (finger_row(t))
      rows.push_back(li);
    else if (!rows.empty() || ++skipped > 2)
      break;
  }
  const std::size_t origin = sys.staff[kStrings - 1].origin;
  for (std::size_t e = first; e < events.size(); ++e) {
    Event& ev = events[e];
    std::vector<int> digits;
    for (std::size_t r : rows) {
      const std::string& t = lines[r].text;
      for (long c = ev.col; c <= ev.last; ++c) {
        long raw = c + static_cast<long>(origin);
        if (raw >= 0 && raw < static_cast<long>(t.size()) && is_digit(t[static_cast<std::size_t>(raw)]))
          digits.push_back(t[static_cast<std::size_t>(raw)] - '0');
      }
    }
    if (digits.empty()) continue;
    std::vector<RawNote*> fretted, all;
    std::sort(ev.notes.begin(), ev.notes.end(), [](const RawNote& a, const RawNote& b) { return a.string < b.string; });
    for (auto& n : ev.notes) {
      all.push_back(&n);
      if (n.fret > 0) fretted.push_back(&n);
    }
    auto& targets = digits.size() == fretted.size() ? fretted : all;
    if (digits.size() != targets.size()) continue;
    for (std::size_t k = 0; k < digits.size(); ++k) targets[k]->finger = digits[k];
  }
}

// Every system's events, with their rhythm-line beats and finger-row fingers. `all_rhythm` (in:
// wanted) stays true only when every system with notes has a rhythm line.
std::vector<Event> read_events(const std::vector<Line>& lines, const Systems& s, const Header& h,
                               const TabReadOptions& options, bool& all_rhythm) {
  // Digit runs per system line; whether the piece uses two-digit frets decides how "108" splits.
  std::vector<std::array<std::vector<Run>, kStrings>> runs(s.systems.size());
  bool two_digit_piece = false;
  for (std::size_t si = 0; si < s.systems.size(); ++si)
    for (std::size_t k = 0; k < kStrings; ++k) {
      runs[si][k] = digit_runs(lines[s.systems[si].line[k]].text, s.systems[si].staff[k]);
      for (auto& r : runs[si][k])
        if (r.digits.size() == 2 && r.digits[0] != '0' && std::stoi(r.digits) <= 24) two_digit_piece = true;
    }
  std::vector<Event> events;
  for (std::size_t si = 0; si < s.systems.size(); ++si) {
    const System& sys = s.systems[si];
    const std::size_t first_event = events.size();
    system_events(lines, sys, si, runs[si], two_digit_piece, events);
    // A rhythm line directly above the system.
    if (all_rhythm) {
      std::optional<std::vector<std::pair<long, double>>> rhythm;
      const std::size_t top = sys.line[0];
      if (top > 0 && !s.in_system[top - 1]) rhythm = rhythm_line(lines[top - 1].text, sys.staff[0].origin);
      if (!rhythm && events.size() > first_event) all_rhythm = false;
      if (rhythm) apply_rhythm(*rhythm, events, first_event);
    }
    if (options.read_fingers && h.fingers_below) apply_finger_rows(lines, sys, s.in_system, events, first_event);
  }
  return events;
}

// When each event starts and how long its notes last (-1: by spacing), and from what.
struct Timing {
  std::string how = "spacing";
  double bpm = 0.0;
  std::vector<double> onset, length;
};

// The events' timing: from the durations list, else the rhythm lines, else the columns' spacing.
Timing event_timing(const std::vector<Event>& events, const Header& h, const TabReadOptions& options, bool all_rhythm,
                    const std::string& source) {
  Timing t;
  t.onset.assign(events.size(), 0.0);
  t.length.assign(events.size(), -1.0);
  t.bpm = options.durations_beats.empty() && h.quarter_bpm ? *h.quarter_bpm : options.bpm;
  const double beat_s = 60.0 / t.bpm;
  if (!options.durations_beats.empty()) {
    if (options.durations_beats.size() < events.size())
      throw InputError::at_line(source, events[options.durations_beats.size()].line_number,
                                "note event " + std::to_string(options.durations_beats.size() + 1) +
                                    " has no length: the durations list gives " +
                                    std::to_string(options.durations_beats.size()) + " for " +
                                    std::to_string(events.size()) + " events");
    if (options.durations_beats.size() > events.size())
      throw InputError(source + ": the durations list gives " + std::to_string(options.durations_beats.size()) +
                       " lengths but the tab has " + std::to_string(events.size()) + " note events");
    t.how = "durations";
    double at = 0;
    for (std::size_t e = 0; e < events.size(); ++e) {
      t.onset[e] = at;
      t.length[e] = options.durations_beats[e] * beat_s;
      at += t.length[e];
    }
  } else if (all_rhythm) {
    t.how = "rhythm line";
    double at = 0, last = 1.0;
    for (std::size_t e = 0; e < events.size(); ++e) {
      if (events[e].beats > 0) last = events[e].beats;
      t.onset[e] = at;
      t.length[e] = last * beat_s;
      at += t.length[e];
    }
  } else {
    for (std::size_t e = 1; e < events.size(); ++e) {
      double step = options.system_gap_s;
      if (events[e].system == events[e - 1].system)
        step = std::clamp(options.seconds_per_column * static_cast<double>(events[e].col - events[e - 1].col),
                          options.min_step_s, options.max_step_s);
      t.onset[e] = t.onset[e - 1] + step;
    }
  }
  return t;
}

// The notes of the events, in event order: the same pitch twice in one event keeps the higher
// string; lengths by spacing last until the next event on the string or the next onset of the pitch.
std::vector<Note> place_notes(const std::vector<Event>& events, const Timing& timing, const Tuning& tuning, int capo,
                              const TabReadOptions& options) {
  struct Placed {
    std::size_t event;
    Note note;
  };
  std::vector<Placed> placed;
  for (std::size_t e = 0; e < events.size(); ++e) {
    std::vector<Note> ev;
    for (const RawNote& r : events[e].notes) {
      Note n;
      n.string = r.string;
      n.finger = r.finger;
      n.fret = r.fret;
      n.pitch = tuning.open(n.string) + capo + n.fret;
      n.onset_s = timing.onset[e];
      n.track = static_cast<int>(events[e].system);
      bool dup = false;
      for (Note& o : ev)
        if (o.pitch == n.pitch) {
          dup = true;
          if (n.string < o.string) o = n;
        } else if (o.string == n.string) {
          dup = true;  // two frets on one string in one column: keep the first
        }
      if (!dup) ev.push_back(n);
    }
    for (Note& n : ev) placed.push_back({e, n});
  }
  for (std::size_t i = 0; i < placed.size(); ++i) {
    Note& n = placed[i].note;
    if (timing.length[placed[i].event] >= 0) {
      n.duration_s = timing.length[placed[i].event];
      continue;
    }
    double end = n.onset_s + options.max_note_s;
    for (std::size_t j = i + 1; j < placed.size(); ++j) {
      const Note& m = placed[j].note;
      if (m.onset_s >= end) break;
      if (placed[j].event == placed[i].event) continue;
      if (m.string == n.string || m.pitch == n.pitch) {
        end = m.onset_s;
        break;
      }
    }
    n.duration_s = std::clamp(end - n.onset_s, options.min_note_s, options.max_note_s);
  }
  std::vector<Note> out;
  out.reserve(placed.size());
  for (auto& p : placed) out.push_back(p.note);
  return out;
}

}  // namespace

Score read_ascii_tab(std::string_view text, const std::string& source, const TabReadOptions& options, TabInfo* info) {
  const std::vector<Line> lines = split_lines(text, source);
  const Systems s = find_systems(lines, source);
  Header h;
  for (std::size_t i = 0; i < lines.size(); ++i)
    if (!s.in_system[i]) read_header_line(lines[i].text, h);
  Score score;
  for (std::size_t n : s.chord_charts)
    score.warnings.push_back("line " + std::to_string(n) + ": a row of chord diagrams, skipped");
  if (options.tuning) {
    h.tuning = options.tuning;
  } else if (!h.tuning) {
    if (auto t = tuning_from_labels(s.systems.front())) {
      h.tuning = t;
      score.warnings.push_back("tuning " + t->to_string() + " taken from the string labels");
    }
  }
  const Tuning tuning = h.tuning.value_or(Tuning::standard());
  bool all_rhythm = options.use_rhythm_line;
  const std::vector<Event> events = read_events(lines, s, h, options, all_rhythm);
  if (events.empty())
    throw InputError::at_line(source, lines[s.systems.front().line[0]].number, "the tab systems hold no frets");
  const Timing timing = event_timing(events, h, options, all_rhythm, source);
  score.notes = place_notes(events, timing, tuning, h.capo, options);
  sort_notes(score);
  update_length(score);
  if (timing.how != "spacing") score.tempo.push_back({0.0, timing.bpm});
  if (h.beats_per_bar > 0 && h.beat_type > 0) score.time_signature = {h.beats_per_bar, h.beat_type};
  for (const Line& l : lines) {
    std::string t = trim(l.text);
    if (!t.empty()) {
      score.title = text::truncate_utf8(text::single_line(t), 80);  // a tab's encoding is unstated too
      break;
    }
  }
  if (h.capo) score.warnings.push_back("capo at fret " + std::to_string(h.capo) + ": frets count from the capo");
  if (info) {
    info->tuning = tuning;
    info->capo = h.capo;
    info->systems = static_cast<int>(s.systems.size());
    info->events = static_cast<int>(events.size());
    info->fingers_below = h.fingers_below;
    info->timing = timing.how;
    info->beats_per_bar = h.beats_per_bar;
    info->beat_type = h.beat_type;
  }
  return score;
}

Score read_ascii_tab_file(const std::string& path, const TabReadOptions& options, TabInfo* info) {
  std::ifstream f(path, std::ios::binary);
  if (!f) throw InputError(path + ": cannot open the file");
  std::string text{std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>()};
  return read_ascii_tab(text, path, options, info);
}

std::vector<double> parse_durations(std::string_view text, const std::string& source) {
  std::vector<double> out;
  std::size_t line = 1;
  std::string tok;
  bool comment = false;
  auto flush = [&] {
    if (tok.empty()) return;
    double v = 0;
    std::size_t slash = tok.find('/');
    try {
      std::size_t used = 0;
      if (slash == std::string::npos) {
        v = std::stod(tok, &used);
        if (used != tok.size()) throw std::invalid_argument("x");
      } else {
        std::string a = tok.substr(0, slash), b = tok.substr(slash + 1);
        std::size_t ua = 0, ub = 0;
        double num = std::stod(a, &ua), den = std::stod(b, &ub);
        if (ua != a.size() || ub != b.size() || den == 0) throw std::invalid_argument("x");
        v = num / den;
      }
    } catch (const std::exception&) {
      throw InputError::at_line(source, line, "'" + tok + "' is not a length in beats (such as 0.5 or 1/3)");
    }
    if (!(v > 0) || v > 1000) throw InputError::at_line(source, line, "'" + tok + "': a length must be > 0 beats");
    out.push_back(v);
    tok.clear();
  };
  for (char c : text) {
    if (c == '\0') throw InputError::at_line(source, line, "binary data (a NUL byte)");
    if (c == '\n') {
      flush();
      comment = false;
      ++line;
    } else if (comment) {
      continue;
    } else if (c == '#') {
      flush();
      comment = true;
    } else if (c == ' ' || c == '\t' || c == ',' || c == ';' || c == '\r') {
      flush();
    } else {
      tok += c;
    }
  }
  flush();
  if (out.empty())
    throw InputError::at_line(source, 1, "no lengths found (expected numbers in beats, such as 1 0.5 0.5)");
  return out;
}

std::vector<double> read_durations_file(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) throw InputError(path + ": cannot open the durations file");
  std::string text{std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>()};
  return parse_durations(text, path);
}

}  // namespace gtr::tabs
