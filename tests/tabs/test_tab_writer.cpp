// ASCII tab out: readable by the reader (a round trip), bars, fingers, wrapping.
#include <gtest/gtest.h>

#include <cctype>
#include <sstream>
#include <vector>

#include "gtr/tabs/tab_reader.h"
#include "gtr/tabs/tab_writer.h"

namespace {

gtr::Score sample() {
  gtr::Score s;
  // (onset, string, fret, finger): a melody over a bass, chords, a two-digit fret.
  struct N {
    double t;
    int s, f, fi;
  };
  const N ns[] = {{0.0, 6, 3, 3}, {0.0, 2, 1, 1},  {0.25, 3, 0, 0}, {0.5, 1, 0, 0}, {0.75, 2, 3, 4},
                  {1.0, 5, 2, 2}, {1.0, 1, 12, 4}, {1.5, 3, 2, 1},  {1.5, 4, 2, 2}, {1.5, 5, 0, 0}};
  gtr::Tuning t;
  for (const N& n : ns) {
    gtr::Note x;
    x.onset_s = n.t;
    x.duration_s = 0.25;
    x.string = n.s;
    x.fret = n.f;
    x.finger = n.fi;
    x.pitch = t.open(n.s) + n.f;
    s.notes.push_back(x);
  }
  // Many more bars so that wrapping happens.
  for (int k = 0; k < 60; ++k) {
    gtr::Note x;
    x.onset_s = 2.0 + 0.25 * k;
    x.duration_s = 0.25;
    x.string = 1 + k % 6;
    x.fret = (k * 7) % 13;
    x.finger = x.fret == 0 ? 0 : 1 + k % 4;
    x.pitch = t.open(x.string) + x.fret;
    s.notes.push_back(x);
  }
  s.tempo.push_back({0.0, 120.0});
  gtr::sort_notes(s);
  return s;
}

}  // namespace

TEST(TabWriter, AsciiRoundTripKeepsStringsFretsFingersAndOrder) {
  const gtr::Score in = sample();
  gtr::tabs::AsciiTabOptions o;
  o.beats_per_bar = 4;
  std::ostringstream text;
  gtr::tabs::write_ascii_tab(text, in, gtr::Tuning::standard(), o);
  std::istringstream lines(text.str());
  std::string line;
  int bars = 0;
  while (std::getline(lines, line)) {
    EXPECT_LE(line.size(), 80u) << line;
    if (line.rfind("e|", 0) == 0)
      for (std::size_t i = 2; i + 1 < line.size(); ++i) bars += line[i] == '|';
  }
  EXPECT_GE(bars, 4) << text.str();  // 17 s at 120 bpm in 4/4 = 8 bars, some at system ends
  const gtr::Score out = gtr::tabs::read_ascii_tab(text.str(), "roundtrip");
  ASSERT_EQ(out.notes.size(), in.notes.size()) << text.str();
  for (std::size_t i = 0; i < in.notes.size(); ++i) {
    EXPECT_EQ(out.notes[i].string, in.notes[i].string) << i;
    EXPECT_EQ(out.notes[i].fret, in.notes[i].fret) << i;
    EXPECT_EQ(out.notes[i].pitch, in.notes[i].pitch) << i;
    if (in.notes[i].fret > 0) {
      EXPECT_EQ(out.notes[i].finger, in.notes[i].finger) << i << "\n" << text.str();
    }
  }
  // Spacing follows time: within a system, onsets come back within the 0.06 s column quantum
  // (plus bar lines); check the first system's steps.
  EXPECT_NEAR(out.notes[2].onset_s, 0.25, 0.07);
}

TEST(TabWriter, TuningLabelsAndHeaderReadBack) {
  gtr::Score s;
  gtr::Note n;
  n.string = 6;
  n.fret = 0;
  n.pitch = 38;
  s.notes.push_back(n);
  std::ostringstream text;
  gtr::tabs::write_ascii_tab(text, s, gtr::Tuning::parse("DADGBE"));
  EXPECT_NE(text.str().find("Tuning: D A D G B E"), std::string::npos) << text.str();
  EXPECT_NE(text.str().find("\nD|-0-"), std::string::npos) << text.str();
  gtr::Score back = gtr::tabs::read_ascii_tab(text.str(), "d");
  ASSERT_EQ(back.notes.size(), 1u);
  EXPECT_EQ(back.notes[0].pitch, 38);
}

// Bars from the score's time signature: 3/4 at 120 bpm is 1.5 s a bar, so with a note every
// 0.5 s every whole bar holds three; the header names the metre and the reader reads it back.
TEST(TabWriter, BarsFromTheScoresTimeSignature) {
  gtr::Score s;
  const gtr::Tuning t;
  for (int k = 0; k < 36; ++k) {
    gtr::Note x;
    x.onset_s = 0.5 * k;
    x.duration_s = 0.5;
    x.string = 1;
    x.fret = k % 12 + 1;
    x.finger = 1 + k % 4;
    x.pitch = t.open(1) + x.fret;
    s.notes.push_back(x);
  }
  s.tempo.push_back({0.0, 120.0});
  s.time_signature = {3, 4};
  std::ostringstream text;
  gtr::tabs::write_ascii_tab(text, s, t);
  EXPECT_NE(text.str().find("Time: 3/4\n"), std::string::npos) << text.str();
  std::istringstream lines(text.str());
  std::string line;
  int whole_bars = 0, systems = 0;
  while (std::getline(lines, line)) {
    EXPECT_LE(line.size(), 80u) << line;
    if (line.rfind("e|", 0) != 0) continue;
    ++systems;
    // Segments between bar lines; the first and last of a system may be parts of a bar.
    std::vector<int> counts;
    int n = 0;
    for (std::size_t i = 2; i < line.size(); ++i) {
      if (line[i] == '|')
        counts.push_back(n), n = 0;
      else if (std::isdigit(static_cast<unsigned char>(line[i])) &&
               !std::isdigit(static_cast<unsigned char>(line[i - 1])))
        ++n;
    }
    for (std::size_t b = 1; b + 1 < counts.size(); ++b) {
      EXPECT_EQ(counts[b], 3) << line;
      ++whole_bars;
    }
  }
  EXPECT_GE(systems, 2) << text.str();  // 36 notes do not fit in 80 columns
  EXPECT_GE(whole_bars, 6) << text.str();
  const gtr::Score back = gtr::tabs::read_ascii_tab(text.str(), "bars");
  EXPECT_EQ(back.time_signature.beats, 3);
  EXPECT_EQ(back.time_signature.beat_type, 4);
  ASSERT_EQ(back.notes.size(), s.notes.size());
  for (std::size_t i = 0; i < s.notes.size(); ++i) {
    EXPECT_EQ(back.notes[i].fret, s.notes[i].fret) << i;
    EXPECT_EQ(back.notes[i].finger, s.notes[i].finger) << i;
  }
  // No metre, or bars turned off: no bar lines inside the systems.
  for (int off : {0, 1}) {
    gtr::Score u = s;
    gtr::tabs::AsciiTabOptions o;
    if (off)
      o.beats_per_bar = -1;
    else
      u.time_signature = {};
    std::ostringstream plain;
    gtr::tabs::write_ascii_tab(plain, u, t, o);
    EXPECT_EQ(plain.str().find("Time:"), std::string::npos);
    std::istringstream pl(plain.str());
    while (std::getline(pl, line))
      if (line.rfind("e|", 0) == 0) {
        EXPECT_EQ(line.find('|', 2), line.size() - 1) << line;
      }
  }
}
