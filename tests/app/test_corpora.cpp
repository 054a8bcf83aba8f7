// Real-world corpora through the whole program: every file of ../shared/data/midi-edge (the defects
// real MIDI files have, and two files that are not MIDI at all) goes through
// `tab` and `render`. Either command succeeds, or (for the files no reader can take) ends with one
// line naming the file and exit 1; never a crash, a signal, an uncaught exception or a sanitizer
// report (scripts/sanitize.sh runs this suite under ASan + UBSan). Skipped, saying where it looked,
// when the shared data is absent. `render` runs at 8 kHz: the stages are the same, the hour-long
// GS/XG sound-set files take a sixth of the synth time.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "child_process.h"

namespace fs = std::filesystem;
using namespace gtr::test;

namespace {

bool contains(const std::string& s, const std::string& what) { return s.find(what) != std::string::npos; }

std::vector<fs::path> midi_files(const fs::path& dir) {
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().extension() == ".mid") files.push_back(e.path());
  std::sort(files.begin(), files.end());
  return files;
}

// No crash: exit 0, or exit 1 with the last stderr line a "guitarist:" message naming the file.
void expect_no_crash(const ChildResult& r, const fs::path& file, const char* command) {
  SCOPED_TRACE(std::string(command) + " " + file.filename().string());
  EXPECT_FALSE(r.timed_out);
  EXPECT_EQ(r.term_signal, 0) << "killed by signal " << r.term_signal << "\n" << r.err;
  EXPECT_TRUE(r.exit_code == 0 || r.exit_code == 1) << "exit " << r.exit_code << "\n" << r.err;
  for (const char* bad : {"Sanitizer", "runtime error:", "terminate called", "error: std::"})
    EXPECT_FALSE(contains(r.err, bad)) << r.err;
  if (r.exit_code == 1) {
    std::string last = r.err;
    while (!last.empty() && last.back() == '\n') last.pop_back();
    last = last.substr(last.rfind('\n') == std::string::npos ? 0 : last.rfind('\n') + 1);
    EXPECT_TRUE(contains(last, "guitarist: " + file.string())) << r.err;
  }
}

// Runs both commands on every file; returns how many files every command read.
int run_corpus(const fs::path& dir) {
  const fs::path out = fresh_dir("corpus_" + dir.filename().string());
  const std::string wav = (out / "x.wav").string();
  int read = 0;
  for (const fs::path& f : midi_files(dir)) {
    const ChildResult tab = run_guitarist({"tab", "--format", "csv", f.string()});
    expect_no_crash(tab, f, "tab");
    const ChildResult render = run_guitarist({"render", f.string(), "-o", wav, "--rate", "8000"});
    expect_no_crash(render, f, "render");
    EXPECT_EQ(tab.exit_code, render.exit_code) << f << ": tab and render disagree on whether the file can be read";
    read += tab.exit_code == 0 && render.exit_code == 0;
    fs::remove(wav);
  }
  fs::remove_all(out);
  return read;
}

}  // namespace

TEST(Corpus, EveryMidiEdgeFileThroughTabAndRender) {
  GTR_REQUIRE_SHARED(dir, "midi-edge");
  const auto files = midi_files(dir);
  ASSERT_GT(files.size(), 0u);
  // Two files are not MIDI (empty, and text): refused by name; every other one is played.
  EXPECT_EQ(run_corpus(dir), static_cast<int>(files.size()) - 2);
}

// classtab-midi: Cli/EveryClassTabMidiFile.GoesThroughTabAndRender/* (test_cli.cpp) plays every file through both.

// Text in any encoding (issue 21): every file's JSON is read by a strict UTF-8 parser (nlohmann's,
// which refuses ill-formed UTF-8) and its MusicXML is well-formed for xmllint. 9 of the 60
// classtab-midi files hold Latin-1, Windows-1251 or Big5 meta text; 2 of them used to end the JSON
// with "invalid UTF-8 byte". Returns how many files were checked.
namespace {

bool have_xmllint() { return std::system("command -v xmllint >/dev/null 2>&1") == 0; }

int expect_valid_text_outputs(const fs::path& dir) {
  const fs::path out = fresh_dir("text_" + dir.filename().string());
  const std::string xml = (out / "x.musicxml").string();
  int checked = 0;
  for (const fs::path& f : midi_files(dir)) {
    SCOPED_TRACE(f.filename().string());
    const ChildResult json = run_guitarist({"tab", "--format", "json", f.string()});
    expect_no_crash(json, f, "tab --format json");
    if (json.exit_code != 0) continue;  // not MIDI at all: refused by name (expect_no_crash)
    try {
      const auto j = nlohmann::json::parse(json.out);
      EXPECT_TRUE(j.contains("title")) << json.out.substr(0, 200);
    } catch (const nlohmann::json::exception& e) {
      ADD_FAILURE() << "JSON a strict parser refuses: " << e.what();
    }
    const ChildResult musicxml = run_guitarist({"tab", "--format", "musicxml", "-o", xml, f.string()});
    EXPECT_EQ(musicxml.exit_code, 0) << musicxml.err;
    if (musicxml.exit_code != 0) continue;
    const int lint = std::system(("xmllint --noout '" + xml + "' 2>&1").c_str());
    EXPECT_EQ(lint, 0) << "xmllint refuses the MusicXML of " << f;
    fs::remove(xml);
    ++checked;
  }
  fs::remove_all(out);
  return checked;
}

}  // namespace

TEST(Corpora, ClassTabMidiTextIsValidUtf8InJsonAndMusicXml) {
  GTR_REQUIRE_SHARED(dir, "classtab-midi");
  if (!have_xmllint()) GTEST_SKIP() << "xmllint not installed (Debian: libxml2-utils); skipping";
  EXPECT_EQ(expect_valid_text_outputs(dir), static_cast<int>(midi_files(dir).size()));
}

TEST(Corpora, MidiEdgeTextIsValidUtf8InJsonAndMusicXml) {
  GTR_REQUIRE_SHARED(dir, "midi-edge");
  if (!have_xmllint()) GTEST_SKIP() << "xmllint not installed (Debian: libxml2-utils); skipping";
  EXPECT_EQ(expect_valid_text_outputs(dir), static_cast<int>(midi_files(dir).size()) - 2);  // the two non-MIDI files
}
