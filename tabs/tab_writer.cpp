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
  const auto& notes = score.notes;
  bool any_finger = false;
  for (const Note& n : notes) any_finger = any_finger || (n.finger >= 1 && n.fret > 0);
  any_finger = any_finger && options.left_fingers;
  const bool own_metre = options.beats_per_bar > 0 && options.beat_type > 0;
  const int beats = own_metre ? options.beats_per_bar : options.beats_per_bar == 0 ? score.time_signature.beats : 0;
  const int beat_type = own_metre ? options.beat_type : score.time_signature.beat_type;
  const double bpm = options.bpm > 0 ? options.bpm : score.tempo.empty() ? 0.0 : score.tempo.front().bpm;
  const double bar_s = beats > 0 && beat_type > 0 && bpm > 0 ? beats * (4.0 / beat_type) * 60.0 / bpm : 0.0;
  if (options.header) {
    out << "Tuning:";
    for (int s = kStrings; s >= 1; --s) out << ' ' << string_label(tuning.open(s));
    out << '\n';
    if (bar_s > 0) out << "Time: " << beats << '/' << beat_type << '\n';
    if (any_finger) out << "left hand fingering below the tab\n";
    out << '\n';
  }
  const std::size_t width_limit = static_cast<std::size_t>(std::max(options.width, 20));

  std::array<std::string, kStrings> lines;
  std::vector<std::string> finger_rows;
  std::string pick_line;
  auto start_system = [&] {
    for (int s = 0; s < kStrings; ++s) {
      lines[static_cast<std::size_t>(s)] = labels[static_cast<std::size_t>(s)];
      lines[static_cast<std::size_t>(s)].resize(label_width, ' ');
      lines[static_cast<std::size_t>(s)] += "|-";
    }
    finger_rows.clear();
    pick_line.assign(label_width + 2, ' ');
  };
  auto pad_all = [&](std::size_t n, char c) {
    for (auto& l : lines) l.append(n, c);
    pick_line.append(n, ' ');
  };
  auto flush = [&] {
    if (lines[0].size() <= label_width + 2) return;
    if (lines[0].back() != '|') {
      for (auto& l : lines) l += '|';
    }
    if (pick_line.find_first_not_of(' ') != std::string::npos) out << pick_line << '\n';
    for (auto& l : lines) out << l << '\n';
    for (auto& r : finger_rows) {
      while (!r.empty() && r.back() == ' ') r.pop_back();
      if (!r.empty()) out << r << '\n';
    }
    out << '\n';
    start_system();
  };
  start_system();
  long bar = 0;
  double prev_onset = 0.0;
  std::size_t prev_col = 0;
  bool first = true;
  std::size_t i = 0;
  while (i < notes.size()) {
    std::size_t j = i;
    while (j < notes.size() && std::abs(notes[j].onset_s - notes[i].onset_s) < 1e-4) ++j;
    std::array<std::string, kStrings> cell;
    std::vector<int> fingers;  // of the fretted notes, top string first
    bool all_fingered = true;
    std::string picks;
    std::size_t width = 1;
    std::array<int, kStrings> finger_of{};
    finger_of.fill(-1);
    for (std::size_t k = i; k < j; ++k) {
      const Note& n = notes[k];
      if (n.string < 1 || n.string > kStrings || n.fret < 0) continue;
      auto& c = cell[static_cast<std::size_t>(n.string - 1)];
      c = std::to_string(n.fret);
      width = std::max(width, c.size());
      finger_of[static_cast<std::size_t>(n.string - 1)] = n.fret > 0 ? n.finger : -2;
      if (options.right_fingers) picks += options.right_fingers[k];
    }
    for (int s = 0; s < kStrings; ++s) {
      int f = finger_of[static_cast<std::size_t>(s)];
      if (f == -2 || f == -1) continue;
      if (f >= 1 && f <= 4)
        fingers.push_back(f);
      else
        all_fingered = false;
    }
    for (int s = 0; s < kStrings; ++s)
      if (finger_of[static_cast<std::size_t>(s)] == -1 && !cell[static_cast<std::size_t>(s)].empty())
        all_fingered = false;
    if (!all_fingered) fingers.clear();
    width = std::max(width, picks.size());
    // Columns before this event: its time since the previous one at 0.06 s per column.
    const double t = notes[i].onset_s;
    std::size_t gap = first ? 0 : static_cast<std::size_t>(std::clamp(std::lround((t - prev_onset) / 0.06), 1L, 10L));
    bool new_bar = false;
    if (bar_s > 0) {
      long b = static_cast<long>(std::floor(t / bar_s + 1e-6));
      new_bar = !first && b > bar;
      bar = b;
    }
    // The next start: `gap` columns after the previous start, past the previous cell, and room
    // for "|-" when a bar begins.
    std::size_t cur = lines[0].size();
    std::size_t desired = first ? cur : std::max(prev_col + gap, cur);
    if (new_bar) desired = std::max(desired, cur + 2);
    if (desired + width + 2 > width_limit) {
      flush();
      cur = desired = lines[0].size();
      new_bar = false;
    }
    pad_all(desired - cur, '-');
    if (new_bar)
      for (auto& l : lines) l[desired - 2] = '|';
    const std::size_t col = lines[0].size();
    for (int s = 0; s < kStrings; ++s) {
      std::string c = cell[static_cast<std::size_t>(s)];
      c.resize(width, '-');
      lines[static_cast<std::size_t>(s)] += c + "-";
    }
    if (options.left_fingers)
      for (std::size_t r = 0; r < fingers.size(); ++r) {
        if (finger_rows.size() <= r) finger_rows.emplace_back();
        finger_rows[r].resize(col, ' ');
        finger_rows[r] += static_cast<char>('0' + fingers[r]);
      }
    pick_line.resize(col, ' ');
    pick_line += picks;
    pick_line.resize(lines[0].size(), ' ');
    prev_onset = t;
    prev_col = col;
    first = false;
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
