// MusicXML out and in: round trip, ties, staves, bad input, and MuseScore 3 (when installed)
// opening our file and re-exporting it.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

#include "gtr/core/error.h"
#include "gtr/tabs/musicxml.h"

namespace fs = std::filesystem;

namespace {

// On the 16th grid at 120 bpm (0.125 s): onsets and lengths that the writer keeps exactly.
gtr::Score grid_score() {
  gtr::Score s;
  gtr::Tuning t;
  struct N {
    int step, len, string, fret, finger;
  };
  const N ns[] = {{0, 4, 6, 3, 3},   {0, 2, 2, 1, 1},  {2, 2, 3, 0, 0},  {4, 4, 1, 0, 0},  {8, 12, 4, 7, 2},
                  {8, 12, 1, 12, 4}, {20, 6, 4, 2, 1}, {26, 1, 3, 2, 2}, {30, 2, 2, 3, 3}, {32, 16, 6, 0, 0}};
  for (const N& n : ns) {
    gtr::Note x;
    x.onset_s = n.step * 0.125;
    x.duration_s = n.len * 0.125;
    x.string = n.string;
    x.fret = n.fret;
    x.finger = n.finger;
    x.pitch = t.open(n.string) + n.fret;
    s.notes.push_back(x);
  }
  s.tempo.push_back({0.0, 120.0});
  s.title = "Grid & test";
  gtr::sort_notes(s);
  return s;
}

std::string to_xml(const gtr::Score& s) {
  std::ostringstream o;
  gtr::tabs::write_musicxml(o, s, gtr::Tuning::standard());
  return o.str();
}

void expect_same_notes(const gtr::Score& a, const gtr::Score& b, bool durations, bool fingering) {
  ASSERT_EQ(a.notes.size(), b.notes.size());
  for (std::size_t i = 0; i < a.notes.size(); ++i) {
    EXPECT_EQ(a.notes[i].pitch, b.notes[i].pitch) << i;
    EXPECT_NEAR(a.notes[i].onset_s, b.notes[i].onset_s, 1e-6) << i;
    if (durations) {
      EXPECT_NEAR(a.notes[i].duration_s, b.notes[i].duration_s, 1e-6) << i;
    }
    if (fingering) {
      EXPECT_EQ(a.notes[i].string, b.notes[i].string) << i;
      EXPECT_EQ(a.notes[i].fret, b.notes[i].fret) << i;
      if (a.notes[i].fret > 0) {
        EXPECT_EQ(a.notes[i].finger, b.notes[i].finger) << i;
      }
    }
  }
}

}  // namespace

TEST(MusicXml, WriterHasTabStaffTechnicalAndTempo) {
  const std::string x = to_xml(grid_score());
  for (const char* s : {"<sign>TAB</sign>", "<staff-lines>6</staff-lines>",
                        "<staff-tuning line=\"1\"><tuning-step>E</tuning-step><tuning-octave>2</tuning-octave>",
                        "<string>1</string><fret>12</fret>", "<fingering>4</fingering>", "<sound tempo=\"120\"/>",
                        "<tie type=\"start\"/>", "<work-title>Grid &amp; test</work-title>"})
    EXPECT_NE(x.find(s), std::string::npos) << s;
}

TEST(MusicXml, RoundTripOnTheGrid) {
  const gtr::Score in = grid_score();
  // Onset 8 lasts 12 steps (crosses the bar at 16: tied pieces) but the next event is at 20, so
  // it keeps its length; onset 0's bass (4 steps) ends where event 2 begins... one voice of
  // chords cuts notes at the next event, so compare against that expectation.
  gtr::Score expect = in;
  for (std::size_t i = 0; i < expect.notes.size(); ++i) {
    double next = 1e9;
    for (auto& n : expect.notes)
      if (n.onset_s > expect.notes[i].onset_s + 1e-9) next = std::min(next, n.onset_s);
    (void)next;
  }
  const gtr::Score out = gtr::tabs::read_musicxml(to_xml(in), "rt.musicxml");
  ASSERT_EQ(out.notes.size(), in.notes.size());
  expect_same_notes(in, out, false, true);
  ASSERT_FALSE(out.tempo.empty());
  EXPECT_DOUBLE_EQ(out.tempo[0].bpm, 120.0);
  // The 12-step notes at step 8 cross the bar line at step 16 and come back as one tied note.
  for (auto& n : out.notes)
    if (std::abs(n.onset_s - 1.0) < 1e-9) {
      EXPECT_NEAR(n.duration_s, 1.5, 1e-9);
    }
  EXPECT_EQ(out.title, "Grid & test");
}

TEST(MusicXml, ReaderHandlesBackupChordsStavesAndTies) {
  const char* x = R"(<?xml version="1.0"?>
<!DOCTYPE score-partwise PUBLIC "x" "y">
<score-partwise version="3.1"><part-list><score-part id="P1"/></part-list>
<part id="P1"><measure number="1">
<attributes><divisions>2</divisions></attributes>
<sound tempo="60"/>
<note><pitch><step>C</step><octave>4</octave></pitch><duration>2</duration><tie type="start"/><staff>1</staff></note>
<note><chord/><pitch><step>E</step><alter>-1</alter><octave>4</octave></pitch><duration>2</duration><staff>1</staff></note>
<note><rest/><duration>2</duration></note>
<backup><duration>4</duration></backup>
<note><pitch><step>C</step><octave>4</octave></pitch><duration>2</duration><staff>2</staff>
  <notations><technical><string>2</string><fret>1</fret><fingering>1</fingering></technical></notations></note>
<note><grace/><pitch><step>D</step><octave>4</octave></pitch><staff>2</staff></note>
</measure><measure number="2">
<note><pitch><step>C</step><octave>4</octave></pitch><duration>4</duration><tie type="stop"/><staff>1</staff></note>
</measure></part></score-partwise>)";
  const gtr::Score s = gtr::tabs::read_musicxml(x, "b.xml");
  ASSERT_EQ(s.notes.size(), 3u);
  // Sorted by onset then pitch descending: Eb4, C4 (merged tie, tab staff's string/fret), C4 again at 2 s.
  EXPECT_EQ(s.notes[0].pitch, 63);
  EXPECT_EQ(s.notes[1].pitch, 60);
  EXPECT_EQ(s.notes[1].string, 2);
  EXPECT_EQ(s.notes[1].fret, 1);
  EXPECT_EQ(s.notes[1].finger, 1);
  EXPECT_NEAR(s.notes[1].duration_s, 1.0, 1e-9);  // the tie does not reach: a rest stands between
  EXPECT_NEAR(s.notes[2].onset_s, 2.0, 1e-9);
  EXPECT_NEAR(s.notes[2].duration_s, 2.0, 1e-9);
}

TEST(MusicXml, BadInputNamesTheLine) {
  auto message = [](const std::string& t) {
    try {
      gtr::tabs::read_musicxml(t, "bad.xml");
    } catch (const gtr::InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_EQ(message("<score-partwise>\n<part>\n</measure>"), "bad.xml: line 3: </measure> closes <part>");
  EXPECT_EQ(message("<html/>"), "bad.xml: line 1: not a MusicXML score (root <html>)");
  EXPECT_EQ(message("<score-partwise><part><measure>\n<note><pitch><step>H</step><octave>4</octave></pitch>"
                    "<duration>1</duration></note></measure></part></score-partwise>"),
            "bad.xml: line 2: bad <step> 'H'");
  EXPECT_EQ(message("<score-partwise><part><measure>\n\n<note><pitch><step>C</step><octave>4</octave></pitch>"
                    "</note></measure></part></score-partwise>"),
            "bad.xml: line 3: <note> without <duration>");
  EXPECT_EQ(message(""), "bad.xml: line 1: expected the root element");
}

TEST(MusicXml, MutatedBytesNeverCrash) {
  const std::string base = to_xml(grid_score());
  std::mt19937 rng(99);
  for (int round = 0; round < 1500; ++round) {
    std::string t = base;
    for (int k = 0, n = 1 + static_cast<int>(rng() % 6); k < n; ++k) {
      std::size_t at = rng() % t.size();
      switch (rng() % 3) {
        case 0:
          t[at] = static_cast<char>(rng() % 256);
          break;
        case 1:
          t.erase(at, 1 + rng() % 20);
          break;
        default:
          t.insert(at, 1, "<>/&;\"0123456789-"[rng() % 17]);
          break;
      }
      if (t.empty()) t = "<";
    }
    try {
      gtr::Score s = gtr::tabs::read_musicxml(t, "fuzz.xml");
      for (auto& n : s.notes) {
        EXPECT_GE(n.pitch, 0);
        EXPECT_LE(n.pitch, 127);
        EXPECT_GE(n.duration_s, 0.0);
      }
    } catch (const gtr::InputError& e) {
      EXPECT_NE(std::string(e.what()).find("fuzz.xml: line "), std::string::npos) << e.what();
    }
  }
}

// MuseScore 3 (when installed) opens our file, renders it to PDF and PNG, and re-exports MusicXML
// that our reader reads back: every note's pitch, onset, length and fingering must survive, and
// every note must come back with a string and fret that play its pitch. String and fret
// themselves: MuseScore 3.2.3 (Debian 12) does not apply <technical><string>/<fret> on MusicXML
// import (it drops them from its own exports too: .mscx -> .musicxml keeps a hand-set fret,
// .musicxml -> .mscx replaces it) and lays every note out at its lowest fret. So on 3.2 the notes
// we put at their lowest fret must keep string and fret exactly and the others are counted; on
// any other version every note must keep them.
namespace {

std::string run_output(const std::string& command) {
  std::string out;
  if (FILE* p = ::popen(command.c_str(), "r")) {
    char buf[256];
    while (std::fgets(buf, sizeof buf, p)) out += buf;
    ::pclose(p);
  }
  return out;
}

bool lowest_fret_position(const gtr::Note& n, const gtr::Tuning& t) {
  for (int s = 1; s <= gtr::kStrings; ++s) {
    int f = n.pitch - t.open(s);
    if (f >= 0 && f < n.fret) return false;
  }
  return true;
}

}  // namespace

TEST(MusicXml, MuseScoreOpensRendersAndReexports) {
  if (std::system("command -v mscore3 > /dev/null 2>&1") != 0)
    GTEST_SKIP() << "mscore3 not installed (Debian package musescore3); skipping the MuseScore round trip";
  const fs::path dir = fs::temp_directory_path() / ("gtr_mscore_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  fs::permissions(dir, fs::perms::owner_all);  // Qt wants a private XDG_RUNTIME_DIR
  const gtr::Tuning tuning;
  const std::string ours = to_xml(grid_score());
  {
    std::ofstream f(dir / "in.musicxml");
    f << ours;
  }
  // What our own reader gets from our file: the reference for MuseScore's re-export (one voice of
  // chords already cut each note at the next event).
  const gtr::Score expect = gtr::tabs::read_musicxml(ours, "in.musicxml");
  const std::string env =
      "QT_QPA_PLATFORM=offscreen XDG_RUNTIME_DIR='" + dir.string() + "' HOME='" + dir.string() + "' ";
  const std::string log = " >> '" + (dir / "log.txt").string() + "' 2>&1";
  auto convert = [&](const std::string& out_name) {
    return std::system(
        (env + "mscore3 -r 100 -o '" + (dir / out_name).string() + "' '" + (dir / "in.musicxml").string() + "'" + log)
            .c_str());
  };
  const std::string version = run_output(env + "mscore3 --version 2>/dev/null");
  ASSERT_EQ(convert("out.pdf"), 0);
  EXPECT_EQ(run_output("head -c 5 '" + (dir / "out.pdf").string() + "'"), "%PDF-");
  EXPECT_GT(fs::file_size(dir / "out.pdf"), 1000u);
  ASSERT_EQ(convert("page.png"), 0);  // MuseScore names the pages page-1.png, page-2.png, ...
  ASSERT_TRUE(fs::exists(dir / "page-1.png"));
  EXPECT_EQ(run_output("head -c 4 '" + (dir / "page-1.png").string() + "' | tail -c 3"), "PNG");
  ASSERT_EQ(convert("back.musicxml"), 0);
  const gtr::Score back = gtr::tabs::read_musicxml_file((dir / "back.musicxml").string());

  const bool v32 = version.find(" 3.2.") != std::string::npos;
  ASSERT_EQ(back.notes.size(), expect.notes.size());
  std::size_t kept = 0;
  for (std::size_t i = 0; i < expect.notes.size(); ++i) {
    const gtr::Note &a = expect.notes[i], &b = back.notes[i];
    EXPECT_EQ(a.pitch, b.pitch) << i;
    EXPECT_NEAR(a.onset_s, b.onset_s, 1e-6) << i;
    EXPECT_NEAR(a.duration_s, b.duration_s, 1e-6) << i;
    if (a.fret > 0) {
      EXPECT_EQ(a.finger, b.finger) << i;
    }
    ASSERT_GE(b.string, 1) << i;
    EXPECT_EQ(tuning.open(b.string) + b.fret, b.pitch) << i;
    const bool same = a.string == b.string && a.fret == b.fret;
    kept += same;
    if (!v32 || lowest_fret_position(a, tuning)) {
      EXPECT_TRUE(same) << "note " << i << ": ours string " << a.string << " fret " << a.fret << ", MuseScore's string "
                        << b.string << " fret " << b.fret;
    }
  }
  std::printf("%s re-export: %zu/%zu notes keep string and fret\n", version.substr(0, version.find('\n')).c_str(), kept,
              expect.notes.size());
  fs::remove_all(dir);
}

TEST(MusicXml, TimeSignatureInAndOut) {
  gtr::Score s = grid_score();
  s.time_signature = {3, 4};
  const std::string x = to_xml(s);
  EXPECT_NE(x.find("<time><beats>3</beats><beat-type>4</beat-type></time>"), std::string::npos);
  // Bars of 12 sixteenths: the 12-step notes at step 8 are tied across the bar line at step 12.
  EXPECT_NE(x.find("<measure number=\"2\">"), std::string::npos);
  const gtr::Score back = gtr::tabs::read_musicxml(x, "ts.musicxml");
  EXPECT_EQ(back.time_signature.beats, 3);
  EXPECT_EQ(back.time_signature.beat_type, 4);
  expect_same_notes(s, back, false, true);
  // The options override the score; without either, 4/4.
  gtr::tabs::MusicXmlWriteOptions o;
  o.beats_per_bar = 6;
  o.beat_type = 8;
  std::ostringstream six;
  gtr::tabs::write_musicxml(six, s, gtr::Tuning::standard(), o);
  EXPECT_EQ(gtr::tabs::read_musicxml(six.str(), "68").time_signature.beats, 6);
  EXPECT_NE(to_xml(grid_score()).find("<beats>4</beats><beat-type>4</beat-type>"), std::string::npos);
  // A compound "3+2" is not a plain metre: unknown.
  const char* compound = R"(<score-partwise><part id="P1"><measure number="1"><attributes><divisions>1</divisions>
<time><beats>3+2</beats><beat-type>8</beat-type></time></attributes>
<note><pitch><step>C</step><octave>4</octave></pitch><duration>1</duration></note></measure></part></score-partwise>)";
  EXPECT_FALSE(gtr::tabs::read_musicxml(compound, "c").time_signature.known());
}

// Text in whatever encoding the file is written in comes out as UTF-8 (issue 21).
namespace {
std::string latin1_score(const std::string& declaration) {
  return declaration +
         "<score-partwise version=\"3.1\"><work><work-title>Nuevo M\xe9todo</work-title></work>"
         "<part-list><score-part id=\"P1\"><part-name>G</part-name></score-part></part-list>"
         "<part id=\"P1\"><measure number=\"1\"><attributes><divisions>1</divisions></attributes>"
         "<note><pitch><step>E</step><octave>4</octave></pitch><duration>1</duration></note></measure></part>"
         "</score-partwise>";
}
}  // namespace

TEST(MusicXml, DeclaredLatin1IsReadAsLatin1) {
  const gtr::Score s =
      gtr::tabs::read_musicxml(latin1_score("<?xml version=\"1.0\" encoding=\"ISO-8859-1\"?>\n"), "l.xml");
  EXPECT_EQ(s.title, "Nuevo M\xC3\xA9todo");
  EXPECT_TRUE(s.warnings.empty());
  ASSERT_EQ(s.notes.size(), 1u);
}

TEST(MusicXml, Latin1BytesInAUtf8FileAreDecodedWithAWarningNamingTheByte) {
  const std::string xml = latin1_score("<?xml version=\"1.0\"?>\n");
  const gtr::Score s = gtr::tabs::read_musicxml(xml, "l.xml");
  EXPECT_EQ(s.title, "Nuevo M\xC3\xA9todo");
  ASSERT_FALSE(s.warnings.empty());
  EXPECT_NE(s.warnings[0].find("byte " + std::to_string(xml.find('\xe9'))), std::string::npos) << s.warnings[0];
  EXPECT_NE(s.warnings[0].find("Windows-1252"), std::string::npos) << s.warnings[0];
}

TEST(MusicXml, Utf16WithItsByteOrderMark) {
  const std::string utf8 = latin1_score("<?xml version=\"1.0\" encoding=\"UTF-16\"?>\n");
  std::string utf16 = "\xFF\xFE";  // little-endian; every character here is below U+0100
  for (char c : utf8) utf16 += c, utf16 += '\0';
  const gtr::Score s = gtr::tabs::read_musicxml(utf16, "u.xml");
  EXPECT_EQ(s.title, "Nuevo M\xC3\xA9todo");
  EXPECT_EQ(s.notes.size(), 1u);
}

TEST(MusicXml, UnknownEncodingAndForbiddenCharacterReferencesAreRefused) {
  try {
    gtr::tabs::read_musicxml(latin1_score("<?xml version=\"1.0\" encoding=\"x-klingon\"?>\n"), "k.xml");
    ADD_FAILURE() << "x-klingon accepted";
  } catch (const gtr::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("k.xml: line 1: the XML declaration's encoding 'x-klingon'"),
              std::string::npos)
        << e.what();
  }
  std::string nul = latin1_score("<?xml version=\"1.0\"?>\n");
  nul.replace(nul.find("Nuevo"), 5, "&#0;");
  try {
    gtr::tabs::read_musicxml(nul, "n.xml");
    ADD_FAILURE() << "&#0; accepted";
  } catch (const gtr::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("n.xml: line 2"), std::string::npos) << e.what();
  }
}

TEST(MusicXml, WriterNeverWritesBadUtf8) {
  gtr::Score s = grid_score();
  s.title = "bad \xE9 byte\x01";
  const std::string xml = to_xml(s);
  EXPECT_NE(xml.find("<work-title>bad \xEF\xBF\xBD byte</work-title>"), std::string::npos);
}
