// The ASCII tab reader on small hand-written tabs: layouts, marks, timing rules, fingers,
// tunings, and bad input (never a crash; errors name the line).
#include <gtest/gtest.h>

#include <random>

#include "gtr/core/error.h"
#include "gtr/tabs/tab_reader.h"

using gtr::InputError;
using gtr::Score;
using gtr::tabs::read_ascii_tab;
using gtr::tabs::TabInfo;
using gtr::tabs::TabReadOptions;

namespace {

// (string, fret) of each note in order.
std::vector<std::pair<int, int>> sf(const Score& s) {
  std::vector<std::pair<int, int>> v;
  for (auto& n : s.notes) v.push_back({n.string, n.fret});
  return v;
}

const char* kLabelled =
    "Title line\n"
    "\n"
    "e|---0-----|--12--|\n"
    "B|-----1---|------|\n"
    "G|---------|------|\n"
    "D|---------|------|\n"
    "A|---------|------|\n"
    "E|-3-------|--0---|\n";

}  // namespace

TEST(TabReader, LabelledSystemNotesAndSpacingTiming) {
  TabInfo info;
  Score s = read_ascii_tab(kLabelled, "t.txt", {}, &info);
  using P = std::vector<std::pair<int, int>>;
  EXPECT_EQ(sf(s), (P{{6, 3}, {1, 0}, {2, 1}, {1, 12}, {6, 0}}));
  EXPECT_EQ(info.systems, 1);
  EXPECT_EQ(info.events, 4);
  EXPECT_EQ(info.timing, "spacing");
  // Columns 3, 5, 7, 14 from the label (the bar line counts): 2 columns = 0.12 s, 7 = 0.42 s.
  EXPECT_NEAR(s.notes[0].onset_s, 0.0, 1e-9);
  EXPECT_NEAR(s.notes[1].onset_s, 0.12, 1e-9);
  EXPECT_NEAR(s.notes[2].onset_s, 0.24, 1e-9);
  EXPECT_NEAR(s.notes[3].onset_s, 0.66, 1e-9);
  EXPECT_DOUBLE_EQ(s.notes[3].onset_s, s.notes[4].onset_s);  // 12 and 0 overlap: one event
  EXPECT_EQ(s.notes[0].pitch, 43);                           // E2 + 3
  EXPECT_EQ(s.notes[3].pitch, 76);                           // E4 + 12
  // Lasts until the next event on its string, clamped to [0.08, 1.0].
  EXPECT_NEAR(s.notes[1].duration_s, 0.66 - 0.12, 1e-9);
  EXPECT_NEAR(s.notes[0].duration_s, 0.66, 1e-9);
  EXPECT_NEAR(s.notes[3].duration_s, 1.0, 1e-9);
  EXPECT_EQ(s.notes[0].finger, -1);
}

TEST(TabReader, UnlabelledSystemsAndTheGapBetweenThem) {
  const char* t =
      "|-0---|\n|-----|\n|-----|\n|-----|\n|-----|\n|-----|\n"
      "\n"
      "|---2-|\n|-----|\n|-----|\n|-----|\n|-----|\n|-----|\n";
  Score s = read_ascii_tab(t, "u.txt");
  ASSERT_EQ(s.notes.size(), 2u);
  EXPECT_NEAR(s.notes[1].onset_s, 0.25, 1e-9);
  EXPECT_EQ(s.notes[1].track, 1);
}

TEST(TabReader, MarksHarmonicsBendsDeadNotesAndTremolo) {
  const char* t =
      "e|--5h7p5--<12>--7b9--x--000--|\n"
      "B|--------------------------- |\n"
      "G|--3/5--3\\2--(4)--5~---------|\n"
      "D|----------------------------|\n"
      "A|----------------------------|\n"
      "E|----------------------------|  x2\n";
  Score s = read_ascii_tab(t, "m.txt");
  std::vector<int> e, g;
  for (auto& n : s.notes) (n.string == 1 ? e : g).push_back(n.fret);
  EXPECT_EQ(e, (std::vector<int>{5, 7, 5, 7, 0, 0, 0}));  // 12 harmonic, 9 bend target, x left out
  EXPECT_EQ(g, (std::vector<int>{3, 5, 3, 2, 4, 5}));
}

// A line dense with acciaccaturas ("1ac2": grace note 1 before 2) is still a string line.
TEST(TabReader, AcciaccaturaMarksDoNotHideTheLine) {
  const char* t =
      "E||------|------|----------------|\n"
      "B||------|------|----------------|\n"
      "G||------|------|----------------|\n"
      "D||-1ac2-|-1ac2-|-1ac2-1ac2-1ac2-|\n"
      "A||------|------|----------------|\n"
      "E||----0-|----0-|----0----0----0-|\n";
  Score s = read_ascii_tab(t, "ac.txt");
  std::vector<int> d;
  int bass = 0;
  for (auto& n : s.notes) n.string == 4 ? d.push_back(n.fret) : void(bass += n.string == 6 && n.fret == 0);
  EXPECT_EQ(d, (std::vector<int>{1, 2, 1, 2, 1, 2, 1, 2, 1, 2}));
  EXPECT_EQ(bass, 5);
}

TEST(TabReader, RowsOfChordDiagramsAreSkipped) {
  const std::string chart =
      "  G     D     C\n"
      "|-3-| |-2-| |-0-|\n|-0-| |-3-| |-1-|\n|-0-| |-2-| |-0-|\n"
      "|-0-| |-0-| |-2-|\n|-2-| |-0-| |-3-|\n|-3-| |-x-| |-0-|\n\n";
  const std::string music = "|-----|\n|-----|\n|--0--|\n|-----|\n|-----|\n|-----|\n";
  const Score s = read_ascii_tab(chart + music, "chart.txt");
  ASSERT_EQ(s.notes.size(), 1u);
  EXPECT_EQ(s.notes[0].string, 3);
  ASSERT_FALSE(s.warnings.empty());
  EXPECT_EQ(s.warnings[0], "line 2: a row of chord diagrams, skipped");
  try {
    read_ascii_tab(chart, "only.txt");
    FAIL() << "no error";
  } catch (const gtr::InputError& e) {
    EXPECT_STREQ(e.what(), "only.txt: line 2: only chord diagrams, no six-line tab system to play");
  }
  // One box per line is an ordinary short system.
  EXPECT_EQ(read_ascii_tab("|--3--|\n|--0--|\n|--0--|\n|--0--|\n|--2--|\n|--3--|\n", "g.txt").notes.size(), 6u);
}

TEST(TabReader, ThreeDigitRunsFollowThePiece) {
  const char* two = "e|--108--10--|\n|-----------|\n|-----------|\n|-----------|\n|-----------|\n|-----------|\n";
  using P = std::vector<std::pair<int, int>>;
  EXPECT_EQ(sf(read_ascii_tab(two, "a")), (P{{1, 10}, {1, 8}, {1, 10}}));
  const char* one = "e|--108--1--|\n|----------|\n|----------|\n|----------|\n|----------|\n|----------|\n";
  EXPECT_EQ(sf(read_ascii_tab(one, "b")), (P{{1, 1}, {1, 0}, {1, 8}, {1, 1}}));
}

TEST(TabReader, FingersBelowWhenTheLegendSaysSo) {
  std::string tab =
      "e|-----3--|\n"
      "B|--------|\n"
      "G|--------|\n"
      "D|--2--0--|\n"
      "A|--3-----|\n"
      "E|--------|\n"
      "    1  4\n"
      "    2\n";
  Score plain = read_ascii_tab(tab, "f.txt");
  for (auto& n : plain.notes) EXPECT_EQ(n.finger, -1);  // no legend: digits are not fingers
  Score s = read_ascii_tab("left hand fingering below the tab\n\n" + tab, "f.txt");
  ASSERT_EQ(s.notes.size(), 4u);
  // Chord at column 2: D2 (upper row 1), A3 (lower row 2); then e3 with 4 and open D without.
  EXPECT_EQ(s.notes[0].string, 4);
  EXPECT_EQ(s.notes[0].finger, 1);
  EXPECT_EQ(s.notes[1].string, 5);
  EXPECT_EQ(s.notes[1].finger, 2);
  EXPECT_EQ(s.notes[2].string, 1);
  EXPECT_EQ(s.notes[2].finger, 4);
  EXPECT_EQ(s.notes[3].finger, -1);
}

TEST(TabReader, TuningsFromTheHeaderAndTheLabels) {
  const std::string body = "|--0--|\n|-----|\n|-----|\n|-----|\n|-----|\n|--0--|\n";
  auto low = [](const Score& s) { return s.notes.back().pitch; };
  EXPECT_EQ(low(read_ascii_tab("Tuning: D A D G B E\n" + body, "a")), 38);
  EXPECT_EQ(low(read_ascii_tab("tuning DADGBE\n" + body, "b")), 38);
  EXPECT_EQ(low(read_ascii_tab("Drop D tuning\n" + body, "c")), 38);
  EXPECT_EQ(low(read_ascii_tab("6=D  5=G\n" + body, "d")), 38);
  EXPECT_EQ(low(read_ascii_tab(body, "e")), 40);
  Score l = read_ascii_tab("e|--0--|\nB|-----|\nG|-----|\nD|-----|\nA|-----|\nD|--0--|\n", "f");
  EXPECT_EQ(l.notes.back().pitch, 38);
  TabReadOptions o;
  o.tuning = gtr::Tuning::parse("DADGBE");
  EXPECT_EQ(low(read_ascii_tab(body, "g", o)), 38);
  TabInfo info;
  Score c = read_ascii_tab("Capo on II\n" + body, "h", {}, &info);
  EXPECT_EQ(info.capo, 2);
  EXPECT_EQ(c.notes.front().pitch, 66);
  EXPECT_EQ(c.notes.front().fret, 0);
  // The reader says what the tab states; which flag keeps its frets is the command's to say.
  ASSERT_FALSE(c.warnings.empty());
  EXPECT_NE(c.warnings.front().find("capo at fret 2"), std::string::npos);
  for (const std::string& w : c.warnings) EXPECT_EQ(w.find("--"), std::string::npos) << w;
}

TEST(TabReader, TimeSignatureFromTheHeader) {
  const std::string body = "|--0--|\n|-----|\n|-----|\n|-----|\n|-----|\n|--0--|\n";
  EXPECT_FALSE(read_ascii_tab(body, "none").time_signature.known());
  const Score s = read_ascii_tab("Time: 6/8\n" + body, "six");
  EXPECT_EQ(s.time_signature.beats, 6);
  EXPECT_EQ(s.time_signature.beat_type, 8);
  EXPECT_EQ(read_ascii_tab("Time signature 3/4\n" + body, "three").time_signature.beats, 3);
}

TEST(TabReader, DurationsListTimesEachEvent) {
  TabReadOptions o;
  o.durations_beats = {1, 0.5, 0.5, 2};
  o.bpm = 60;
  TabInfo info;
  Score s = read_ascii_tab(kLabelled, "t.txt", o, &info);
  EXPECT_EQ(info.timing, "durations");
  EXPECT_NEAR(s.notes[1].onset_s, 1.0, 1e-9);
  EXPECT_NEAR(s.notes[2].onset_s, 1.5, 1e-9);
  EXPECT_NEAR(s.notes[3].onset_s, 2.0, 1e-9);
  EXPECT_NEAR(s.notes[3].duration_s, 2.0, 1e-9);
  o.durations_beats = {1, 1};
  try {
    read_ascii_tab(kLabelled, "t.txt", o);
    FAIL() << "expected an error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("t.txt: line 3"), std::string::npos) << e.what();
  }
}

TEST(TabReader, RhythmLineAboveTheStaff) {
  const char* t =
      "1 Q  E  E\n"
      "e|-0--1--3-|\n|----------|\n|----------|\n|----------|\n|----------|\n|----------|\n";
  TabInfo info;
  Score s = read_ascii_tab(t, "r.txt", {}, &info);
  EXPECT_EQ(info.timing, "rhythm line");
  ASSERT_EQ(s.notes.size(), 3u);
  EXPECT_NEAR(s.notes[1].onset_s, 0.5, 1e-9);  // a quarter at 120 bpm
  EXPECT_NEAR(s.notes[2].onset_s, 0.75, 1e-9);
  EXPECT_NEAR(s.notes[2].duration_s, 0.25, 1e-9);
}

TEST(TabReader, DurationsFileParsing) {
  auto d = gtr::tabs::parse_durations("1 0.5, 1/3 # comment 9\n2\n", "d.txt");
  ASSERT_EQ(d.size(), 4u);
  EXPECT_NEAR(d[2], 1.0 / 3, 1e-12);
  try {
    gtr::tabs::parse_durations("1\n0.5\nquarter\n", "d.txt");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("d.txt: line 3"), std::string::npos) << e.what();
  }
  EXPECT_THROW(gtr::tabs::parse_durations("1 -2", "d.txt"), InputError);
  EXPECT_THROW(gtr::tabs::parse_durations("1/0", "d.txt"), InputError);
  EXPECT_THROW(gtr::tabs::parse_durations("", "d.txt"), InputError);
}

TEST(TabReader, UnreadableTabsNameTheLine) {
  auto message = [](const std::string& text) {
    try {
      read_ascii_tab(text, "bad.txt");
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_EQ(message("just prose\nno tab here\n"),
            "bad.txt: line 1: no six-line tab system found (expected lines such as e|--0--3--|)");
  EXPECT_EQ(message("intro\n\nG|--0--|\nD|--2--|\nA|-----|\nE|--3--|\n"),
            "bad.txt: line 3: 4 tab lines where a system needs six strings");
  EXPECT_EQ(message(std::string("e|---|\nB|---|\nG|-\0-|\n", 21)),
            "bad.txt: line 3: binary data (a NUL byte), not a text tab");
  EXPECT_EQ(message(""), "bad.txt: line 1: no six-line tab system found (expected lines such as e|--0--3--|)");
}

TEST(TabReader, MutatedBytesNeverCrash) {
  std::mt19937 rng(1234);
  const std::string base = std::string("Tuning: DADGBE\nleft hand fingering below\n") + kLabelled + "  1  2\n";
  for (int round = 0; round < 3000; ++round) {
    std::string t = base;
    int edits = 1 + static_cast<int>(rng() % 8);
    for (int k = 0; k < edits; ++k) {
      std::size_t at = rng() % t.size();
      switch (rng() % 3) {
        case 0:
          t[at] = static_cast<char>(rng() % 256);
          break;
        case 1:
          t.erase(at, 1 + rng() % 5);
          break;
        default:
          t.insert(at, 1, "-|0123456789\n<>xbh( "[rng() % 20]);
          break;
      }
      if (t.empty()) t = "x";
    }
    try {
      Score s = read_ascii_tab(t, "fuzz.txt");
      for (auto& n : s.notes) {
        EXPECT_GE(n.string, 1);
        EXPECT_LE(n.string, 6);
        EXPECT_GE(n.fret, 0);
        EXPECT_LE(n.fret, 24);
        EXPECT_GE(n.duration_s, 0.0);
      }
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("fuzz.txt: line "), std::string::npos) << e.what();
    }
  }
}

// A tab's title line in Latin-1 becomes UTF-8, and a long one is cut between characters.
TEST(TabReader, TitleIsDecodedAndCutBetweenCharacters) {
  const std::string tab =
      std::string("Lagrima - Francisco T\xe1rrega\n\n") + (kLabelled + std::string(kLabelled).find("e|"));
  EXPECT_EQ(read_ascii_tab(tab, "t.txt").title, "Lagrima - Francisco T\xC3\xA1rrega");
  std::string long_title(79, 'x');
  long_title += "\xC3\xA9 and more";  // é straddles byte 80
  EXPECT_EQ(read_ascii_tab(long_title + "\n\n" + (kLabelled + std::string(kLabelled).find("e|")), "t.txt").title,
            std::string(79, 'x'));
}
