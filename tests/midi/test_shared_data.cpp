// The reader on the shared research data (never copied into the repository): the midi-edge
// suite per its expected.csv, ClassTab's own MIDI files, and the ClassTab truth files whose
// onsets are known exactly.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "gtr/core/error.h"
#include "gtr/midi/smf_reader.h"
#include "gtr/midi/smf_writer.h"
#include "shared_data.h"

namespace gtr::midi {
namespace {

namespace fs = std::filesystem;

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream ss(line);
  std::string cell;
  while (std::getline(ss, cell, ',')) out.push_back(cell);
  if (!line.empty() && line.back() == ',') out.emplace_back();
  return out;
}

struct EdgeRow {
  std::string file, expect;
  int note_ons = -1;
};

std::vector<EdgeRow> edge_rows(const fs::path& dir) {
  std::ifstream in(dir / "expected.csv");
  std::string line;
  std::getline(in, line);  // file,bytes,sha256,expect,note_ons
  std::vector<EdgeRow> rows;
  while (std::getline(in, line)) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    const auto cells = split(line);
    if (cells.size() < 5) continue;
    EdgeRow r{cells[0], cells[3]};
    if (!cells[4].empty()) r.note_ons = std::stoi(cells[4]);
    rows.push_back(r);
  }
  return rows;
}

Score read_edge(const fs::path& dir, const std::string& name) {
  ReadOptions o;
  o.include_drums = true;  // note_ons counts every note-on, drums too (test-all-gm-percussion is all channel 10)
  return read_smf_file((dir / name).string(), o);
}

TEST(MidiEdge, EveryFileAsExpectedCsvSays) {
  GTR_REQUIRE_SHARED(dir, "midi-edge");
  const auto rows = edge_rows(dir);
  ASSERT_EQ(rows.size(), 72u);
  for (const EdgeRow& r : rows) {
    SCOPED_TRACE(r.file);
    const std::string path = (dir / r.file).string();
    if (r.expect == "reject") {
      try {
        read_edge(dir, r.file);
        ADD_FAILURE() << "accepted a file to reject";
      } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find(r.file), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("byte "), std::string::npos) << e.what();
      }
      continue;
    }
    ASSERT_TRUE(r.expect == "read" || r.expect == "tolerate") << r.expect;
    Score s;
    ASSERT_NO_THROW(s = read_edge(dir, r.file));
    EXPECT_EQ(static_cast<int>(s.notes.size()), r.note_ons);
    for (const Note& n : s.notes) {
      EXPECT_GE(n.duration_s, 0.0);
      EXPECT_GE(n.onset_s, 0.0);
    }
    // Valid files read without a complaint (the SMPTE Offset warning aside).
    if (r.expect == "read" && r.file != "test-smpte-offset.mid") {
      EXPECT_TRUE(s.warnings.empty()) << s.warnings.front();
    }
    if (r.expect == "tolerate") {
      EXPECT_FALSE(s.warnings.empty());
    }
  }
}

TEST(MidiEdge, TimingOfSelectedFiles) {
  GTR_REQUIRE_SHARED(dir, "midi-edge");
  {  // one note each 0.5 s, 4.0 s in all
    const Score s = read_edge(dir, "test-c-major-scale.mid");
    ASSERT_EQ(s.notes.size(), 8u);
    for (std::size_t i = 0; i < 8; ++i) EXPECT_NEAR(s.notes[i].onset_s, 0.5 * static_cast<double>(i), 1e-9);
    EXPECT_EQ(s.notes[0].pitch, 60);
    EXPECT_EQ(s.notes[7].pitch, 72);
    EXPECT_NEAR(s.length_s, 4.0, 1e-9);
  }
  for (const char* vlq : {"test-vlq-2-byte.mid", "test-vlq-3-byte.mid", "test-vlq-4-byte.mid"})
    EXPECT_NEAR(read_edge(dir, vlq).length_s, 4.0, 1e-9) << vlq;
  EXPECT_NEAR(read_edge(dir, "test-track-length.mid").length_s, 1.5, 1e-9);
  EXPECT_NEAR(read_edge(dir, "test-silence-end-of-track.mid").length_s, 5.0, 1e-9);
  EXPECT_NEAR(read_edge(dir, "test-silence-all-notes-off.mid").length_s, 5.0, 1e-9);
  {  // format 2: the second scale follows the first
    const Score s = read_edge(dir, "test-2-tracks-type-2.mid");
    double last_track0 = 0, first_track1 = 1e9;
    for (const Note& n : s.notes) {
      if (n.track == 0) last_track0 = std::max(last_track0, n.onset_s + n.duration_s);
      if (n.track == 1) first_track1 = std::min(first_track1, n.onset_s);
    }
    EXPECT_LE(last_track0, first_track1 + 1e-9);
  }
  {  // format 1: the two scales sound together
    const Score s = read_edge(dir, "test-2-tracks-type-1.mid");
    ASSERT_EQ(s.notes.size(), 16u);
    for (std::size_t i = 0; i < 16; i += 2) EXPECT_NEAR(s.notes[i].onset_s, s.notes[i + 1].onset_s, 1e-9);
  }
  {  // 90 bpm at 100 ticks per quarter, about 10.6 s
    const Score s = read_edge(dir, "test-karaoke-kar.mid");
    ASSERT_FALSE(s.tempo.empty());
    EXPECT_NEAR(s.tempo.back().bpm, 90.0, 0.01);
    EXPECT_NEAR(s.length_s, 10.6, 0.3);
  }
  {  // SMPTE offset of a minute: not applied, but said
    const Score s = read_edge(dir, "test-smpte-offset.mid");
    EXPECT_LT(s.notes.at(0).onset_s, 1.0);
    ASSERT_FALSE(s.warnings.empty());
    EXPECT_NE(s.warnings.front().find("SMPTE"), std::string::npos);
  }
  {  // drums are left out by default
    const Score s = read_smf_file((dir / "test-all-gm-percussion.mid").string());
    EXPECT_TRUE(s.notes.empty());
  }
}

std::vector<fs::path> files_with_extension(const fs::path& dir, const std::string& ext) {
  std::vector<fs::path> out;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.is_regular_file() && e.path().extension() == ext) out.push_back(e.path());
  std::sort(out.begin(), out.end());
  return out;
}

TEST(ClasstabMidi, EveryFileReads) {
  GTR_REQUIRE_SHARED(dir, "classtab-midi");
  const auto files = files_with_extension(dir, ".mid");
  ASSERT_FALSE(files.empty());
  for (const auto& p : files) {
    SCOPED_TRACE(p.filename().string());
    Score s;
    ASSERT_NO_THROW(s = read_smf_file(p.string()));
    EXPECT_GT(s.notes.size(), 0u);
    EXPECT_GT(s.length_s, 0.0);
    EXPECT_FALSE(s.title.empty());
  }
}

TEST(ClasstabTruth, OnsetsAndPitchesMatchTheTruthCsv) {
  GTR_REQUIRE_SHARED(dir, "classtab");
  const auto files = files_with_extension(dir, ".mid");
  ASSERT_FALSE(files.empty());
  std::size_t checked = 0;
  for (const auto& p : files) {
    fs::path truth = p;
    truth.replace_extension(".truth.csv");
    if (!fs::exists(truth)) continue;
    SCOPED_TRACE(p.filename().string());
    std::ifstream in(truth);
    std::string line;
    std::getline(in, line);  // onset_s,pitch,string,fret,finger
    std::vector<std::pair<double, int>> expected;
    while (std::getline(in, line)) {
      const auto cells = split(line);
      if (cells.size() >= 2) expected.emplace_back(std::stod(cells[0]), std::stoi(cells[1]));
    }
    const Score s = read_smf_file(p.string());
    ASSERT_EQ(s.notes.size(), expected.size());
    for (std::size_t i = 0; i < expected.size(); ++i) {
      // The CSV has six decimals; onsets are tick / 960.
      ASSERT_NEAR(s.notes[i].onset_s, expected[i].first, 1e-6) << "note " << i;
      ASSERT_EQ(s.notes[i].pitch, expected[i].second) << "note " << i;
    }
    ++checked;
  }
  EXPECT_GT(checked, 0u);
}

TEST(ClasstabMidi, WriterRoundTripKeepsEveryNote) {
  GTR_REQUIRE_SHARED(dir, "classtab");
  const auto files = files_with_extension(dir, ".mid");
  ASSERT_FALSE(files.empty());
  for (std::size_t k = 0; k < std::min<std::size_t>(files.size(), 10); ++k) {
    SCOPED_TRACE(files[k].filename().string());
    const Score in = read_smf_file(files[k].string());
    const Score out = read_smf(write_smf(in, 480), "round.mid");
    ASSERT_EQ(out.notes.size(), in.notes.size());
    for (std::size_t i = 0; i < in.notes.size(); ++i) {
      ASSERT_NEAR(out.notes[i].onset_s, in.notes[i].onset_s, 1e-6);
      ASSERT_NEAR(out.notes[i].duration_s, in.notes[i].duration_s, 1e-6);
      ASSERT_EQ(out.notes[i].pitch, in.notes[i].pitch);
    }
  }
}

}  // namespace
}  // namespace gtr::midi
