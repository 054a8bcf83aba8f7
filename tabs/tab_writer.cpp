#include "gtr/tabs/tab_writer.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

namespace gtr::tabs {

namespace {

std::string string_label(int open_pitch) {
  static const char* names[] = {"C", "C#", "D", "D#", "E", "F", "F#", "G", "G#", "A", "A#", "B"};
  return names[((open_pitch % 12) + 12) % 12];
}

}  // namespace

void write_ascii_tab(std::ostream& out, const Score& score, const Tuning& tuning, const AsciiTabOptions& options) {
  // Label column: the open string's note name, high string in lower case as tabs write it.
  std::array<std::string, kStrings> labels;
  std::size_t label_width = 1;
  for (int s = 1; s <= kStrings; ++s) {
    std::string l = string_label(tuning.open(s));
    if (s == 1) l[0] = static_cast<char>(std::tolower(static_cast<unsigned char>(l[0])));
    labels[static_cast<std::size_t>(s - 1)] = l;
    label_width = std::max(label_width, l.size());
  }
  std::array<std::string, kStrings> lines;
  std::string finger_line, pick_line;
  bool any_finger = false;
  auto start_system = [&] {
    for (int s = 0; s < kStrings; ++s) {
      lines[static_cast<std::size_t>(s)] = labels[static_cast<std::size_t>(s)];
      lines[static_cast<std::size_t>(s)].resize(label_width, ' ');
      lines[static_cast<std::size_t>(s)] += "|-";
    }
    finger_line.assign(label_width + 2, ' ');
    pick_line.assign(label_width + 2, ' ');
    any_finger = false;
  };
  auto flush = [&] {
    if (lines[0].size() <= label_width + 2) return;
    bool any_pick = pick_line.find_first_not_of(' ') != std::string::npos;
    if (any_pick) out << pick_line << '\n';
    for (auto& l : lines) out << l << "|\n";
    if (options.left_fingers && any_finger) {
      while (!finger_line.empty() && finger_line.back() == ' ') finger_line.pop_back();
      out << finger_line << '\n';
    }
    out << '\n';
    start_system();
  };
  start_system();
  std::size_t i = 0;
  const auto& notes = score.notes;
  while (i < notes.size()) {
    std::size_t j = i;
    while (j < notes.size() && std::abs(notes[j].onset_s - notes[i].onset_s) < 1e-4) ++j;
    std::array<std::string, kStrings> cell;
    std::string fingers, picks;
    std::size_t width = 1;
    for (std::size_t k = i; k < j; ++k) {
      const Note& n = notes[k];
      if (n.string < 1 || n.string > kStrings || n.fret < 0) continue;
      auto& c = cell[static_cast<std::size_t>(n.string - 1)];
      c = std::to_string(n.fret);
      width = std::max(width, c.size());
      if (n.finger > 0) fingers += static_cast<char>('0' + n.finger);
      if (options.right_fingers) picks += options.right_fingers[k];
    }
    width = std::max({width, fingers.size(), picks.size()});
    if (lines[0].size() + width + 2 > static_cast<std::size_t>(options.width)) flush();
    for (int s = 0; s < kStrings; ++s) {
      std::string c = cell[static_cast<std::size_t>(s)];
      c.resize(width, '-');
      lines[static_cast<std::size_t>(s)] += c + "-";
    }
    // Stacked chord fingers are written side by side, top string first.
    std::string f = fingers;
    f.resize(width + 1, ' ');
    finger_line += f;
    any_finger = any_finger || !fingers.empty();
    std::string p = picks;
    p.resize(width + 1, ' ');
    pick_line += p;
    i = j;
  }
  flush();
}

void write_csv(std::ostream& out, const Score& score) {
  out << "onset_s,pitch,string,fret,finger\n";
  char buf[96];
  for (const Note& n : score.notes) {
    std::snprintf(buf, sizeof buf, "%.6f,%d,%d,%d,%d\n", n.onset_s, n.pitch, n.string, n.fret, n.finger);
    out << buf;
  }
}

}  // namespace gtr::tabs
