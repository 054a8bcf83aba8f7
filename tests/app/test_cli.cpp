#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "band_midi.h"
#include "gtr/ik/bvh.h"
#include "scratch.h"
#include "shared_data.h"
#include "slowdown.h"

namespace fs = std::filesystem;

namespace {

struct Result {
  int status;
  std::string out, err;
};

// Runs the guitarist binary with `args` (shell words), capturing stdout and stderr.
Result run(const std::string& args) {
  const fs::path dir =
      gtr::test::removed_after_a_clean_run(fs::temp_directory_path() / ("gtr_cli_" + std::to_string(::getpid())));
  const std::string out = (dir / "stdout").string(), err = (dir / "stderr").string();
  const std::string cmd = gtr::test::guitarist_binary().string() + " " + args + " >" + out + " 2>" + err;
  const int raw = std::system(cmd.c_str());
  auto slurp = [](const std::string& p) {
    std::ifstream f(p);
    std::stringstream ss;
    ss << f.rdbuf();
    return ss.str();
  };
  return {WIFEXITED(raw) ? WEXITSTATUS(raw) : -1, slurp(out), slurp(err)};
}

std::string golden_path(const std::string& name) { return std::string(GTR_SOURCE_DIR) + "/tests/app/golden/" + name; }

}  // namespace

TEST(Cli, TabCsvOfTheBuiltinPieceMatchesTheGolden) {
  Result r = run("tab --format csv --fingering lowest");
  ASSERT_EQ(r.status, 0) << r.err;
  std::ifstream f(golden_path("romance_lowest.csv"));
  ASSERT_TRUE(f) << "missing golden file";
  std::stringstream golden;
  golden << f.rdbuf();
  EXPECT_EQ(r.out, golden.str());
}

TEST(Cli, TabCsvHasTheContractHeader) {
  Result r = run("tab --format csv");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(r.out.substr(0, r.out.find('\n')), "onset_s,pitch,string,fret,finger");
}

TEST(Cli, AsciiTabShowsSixLabelledStrings) {
  Result r = run("tab");
  ASSERT_EQ(r.status, 0) << r.err;
  for (const char* label : {"\ne|-", "\nB|-", "\nG|-", "\nD|-", "\nA|-", "\nE|-"})
    EXPECT_NE(r.out.find(label), std::string::npos) << label;
  std::istringstream lines(r.out);
  std::string line;
  while (std::getline(lines, line)) EXPECT_LE(line.size(), 80u) << line;
}

TEST(Cli, TabWritesToAFileWithDashO) {
  const fs::path p = fs::temp_directory_path() / ("gtr_tab_" + std::to_string(::getpid()) + ".csv");
  Result r = run("tab --format csv -o " + p.string());
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_TRUE(r.out.empty());
  EXPECT_GT(fs::file_size(p), 100u);
  fs::remove(p);
}

TEST(Cli, RenderWritesAWav) {
  const fs::path p = fs::temp_directory_path() / ("gtr_render_" + std::to_string(::getpid()) + ".wav");
  Result r = run("render -o " + p.string());
  ASSERT_EQ(r.status, 0) << r.err;
  ASSERT_TRUE(fs::exists(p));
  EXPECT_GT(fs::file_size(p), 48000u * 2 * 20);  // more than 20 s of 16-bit mono
  fs::remove(p);
}

TEST(Cli, UnknownOptionIsAOneLineErrorWithNonZeroExit) {
  Result r = run("tab --no-such-option");
  EXPECT_NE(r.status, 0);
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_NE(r.err.find("--no-such-option"), std::string::npos);
}

TEST(Cli, MissingFileNamesTheFile) {
  Result r = run("tab /nonexistent/song.mid");
  EXPECT_NE(r.status, 0);
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_NE(r.err.find("/nonexistent/song.mid"), std::string::npos);
}

TEST(Cli, UnwritableOutputIsAnErrorAndLeavesNothing) {
  Result r = run("render -o /nonexistent-dir/out.wav");
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.err.find("/nonexistent-dir/out.wav"), std::string::npos);
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
}

// Every file of ../shared/data/classtab-midi through `tab` and `render`, one test per file, so that
// ctest runs them side by side and names the file that fails (under the sanitizers this is the
// suite's longest work: one test for all 60 files took most of the ASan job's time, on one core).
std::vector<std::string> classtab_midi_files() {
  std::vector<std::string> names;
  const fs::path dir = gtr::test::shared_folder("classtab-midi");
  if (!dir.empty())
    for (const auto& e : fs::directory_iterator(dir))
      if (e.path().extension() == ".mid") names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

class EveryClassTabMidiFile : public ::testing::TestWithParam<std::string> {};

TEST_P(EveryClassTabMidiFile, GoesThroughTabAndRender) {
  GTR_REQUIRE_SHARED(dir, "classtab-midi");
  const fs::path file = dir / GetParam();
  ASSERT_TRUE(fs::exists(file)) << file << " (listed when the suite was built)";
  const fs::path wav = fs::temp_directory_path() / ("gtr_ct_" + std::to_string(::getpid()) + ".wav");
  Result t = run("tab --format csv '" + file.string() + "'");
  EXPECT_EQ(t.status, 0) << file << ": " << t.err;
  EXPECT_GT(std::count(t.out.begin(), t.out.end(), '\n'), 1) << file;
  // Under the sanitizers one rehearsal round (re-plan, merge, play again: all of its code) rather
  // than the default six, which are most of the render's time and run the same code again.
#if defined(GTR_TEST_ASAN) || defined(GTR_TEST_TSAN)
  const std::string rounds = " --rehearse 1";
#else
  const std::string rounds;
#endif
  Result r = run("render '" + file.string() + "' -o " + wav.string() + rounds);
  EXPECT_EQ(r.status, 0) << file << ": " << r.err;
  EXPECT_TRUE(fs::exists(wav)) << file;
  fs::remove(wav);
}

INSTANTIATE_TEST_SUITE_P(Cli, EveryClassTabMidiFile, ::testing::ValuesIn(classtab_midi_files()),
                         [](const ::testing::TestParamInfo<std::string>& file) {
                           std::string name = file.param.substr(0, file.param.rfind('.'));
                           for (char& c : name)
                             if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
                           return name;
                         });
GTEST_ALLOW_UNINSTANTIATED_PARAMETERIZED_TEST(EveryClassTabMidiFile);  // the shared data is absent

// A tab gives strings and frets; where it gives no fingers, the hands' fingers are the finger
// pass's (and the right hand's alternation), not one finger per fret from the chord's lowest fret,
// which put one fingertip on two strings at a fret. Three ClassTab tabs without fingers, as given:
// 693 of 988 notes hit that way, 942 now.
namespace {

// Renders ClassTab tabs as written (their strings and frets): how many of their notes the hands hit.
std::pair<int, int> hits_rendering_tabs(const fs::path& dir, std::initializer_list<const char*> names) {
  int notes = 0, hits = 0;
  for (const char* name : names) {
    const fs::path tab = dir / (std::string(name) + ".txt");
    EXPECT_TRUE(fs::exists(tab)) << tab;
    const fs::path wav = fs::temp_directory_path() / ("gtr_tab_" + std::to_string(::getpid()) + ".wav");
    Result r = run("render '" + tab.string() + "' -o " + wav.string());
    EXPECT_EQ(r.status, 0) << tab << ": " << r.err;
    fs::remove(wav);
    int n = 0, h = 0;
    const auto at = r.err.find(" notes: ");
    EXPECT_NE(at, std::string::npos) << r.err;
    if (at == std::string::npos) continue;
    const auto from = r.err.rfind(' ', at - 1) + 1;
    EXPECT_EQ(std::sscanf(r.err.c_str() + from, "%d notes: %d hit", &n, &h), 2) << r.err;
    std::printf("%s: %d of %d notes hit\n", name, h, n);
    notes += n, hits += h;
  }
  return {hits, notes};
}

}  // namespace

TEST(Cli, ATabWithoutFingersIsFingeredAsThePlannerFingersItsStrings) {
  GTR_REQUIRE_SHARED(dir, "classtab");
  const auto [hits, notes] = hits_rendering_tabs(dir, {"abreu_ticotico", "allison_almain", "amik_ace"});
  EXPECT_GE(hits, 0.9 * notes) << hits << " of " << notes;
}

// A tab that fingers some of its notes keeps those fingers, and the finger pass fingers the rest
// around them (it did one finger per fret from the chord's lowest: 1,320 of these 1,981 notes hit,
// 2026-12-25; now 1,785).
TEST(Cli, ATabWithSomeFingersIsFingeredAroundThem) {
  GTR_REQUIRE_SHARED(dir, "classtab");
  const auto [hits, notes] =
      hits_rendering_tabs(dir, {"sor_op06_no10_etude_in_c", "giuliani_op048_16", "ponce_prelude_24_in_dm"});
  EXPECT_GE(hits, 0.85 * notes) << hits << " of " << notes;
}

TEST(Cli, TheClassTabMidiFilesAreThere) {
  GTR_REQUIRE_SHARED(dir, "classtab-midi");
  EXPECT_GE(classtab_midi_files().size(), 1u);
}

// `tab --rehearse N` prints the fingering the hands played best, which differs from the optimiser's
// where its hands missed (ff_28_06.mid: stretches the posed hand cannot make), and says so.
TEST(Cli, TabRehearsedPrintsTheFingeringTheHandsPlayedBest) {
  GTR_REQUIRE_SHARED(dir, "classtab-midi");
  const std::string file = "'" + (dir / "ff_28_06.mid").string() + "'";
  Result plain = run("tab --format csv " + file);
  Result rehearsed = run("tab --format csv --rehearse 3 " + file);
  ASSERT_EQ(plain.status, 0) << plain.err;
  ASSERT_EQ(rehearsed.status, 0) << rehearsed.err;
  EXPECT_EQ(plain.err.find("rehearsal:"), std::string::npos) << plain.err;
  EXPECT_NE(rehearsed.err.find("rehearsal: the first fingering hit"), std::string::npos) << rehearsed.err;
  EXPECT_EQ(std::count(plain.out.begin(), plain.out.end(), '\n'),
            std::count(rehearsed.out.begin(), rehearsed.out.end(), '\n'));
  EXPECT_NE(plain.out, rehearsed.out);
}

// A band's file (piano, bass, drums and one guitar part, tests/support/band_midi.h): the guitar part
// plays by default and the summary says so; --list-parts lists every part; --part picks others,
// in every command that reads input (issue 21).
namespace {

std::string write_band_midi() {
  const fs::path dir =
      gtr::test::removed_after_a_clean_run(fs::temp_directory_path() / ("gtr_band_" + std::to_string(::getpid())));
  fs::create_directories(dir);
  const fs::path file = dir / "band.mid";
  const auto bytes = gtr::test::band_midi();
  std::ofstream(file, std::ios::binary)
      .write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
  return file.string();
}

std::vector<int> csv_pitches(const std::string& csv) {
  std::vector<int> pitches;
  std::istringstream in(csv);
  std::string line;
  std::getline(in, line);  // header
  while (std::getline(in, line)) pitches.push_back(std::stoi(line.substr(line.find(',') + 1)));
  std::sort(pitches.begin(), pitches.end());
  return pitches;
}

}  // namespace

TEST(CliParts, TheGuitarPartOfABandsFilePlaysByDefault) {
  const std::string band = write_band_midi();
  const Result r = run("tab --format csv " + band);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(csv_pitches(r.out), (std::vector<int>{64, 67, 71})) << r.out;
  EXPECT_NE(
      r.err.find("guitarist: parts: playing the guitar part 3 'Lead' (Electric Guitar (clean), track 3, channel 3); "
                 "left out 1 'Piano'"),
      std::string::npos)
      << r.err;
  EXPECT_EQ(r.err.find("(drums) left out"), std::string::npos) << "no drum warning beside the part line: " << r.err;
}

TEST(CliParts, ListPartsShowsEveryPartAndWhichPlay) {
  const Result r = run("tab --list-parts " + write_band_midi());
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 5) << r.out;  // header and four parts
  EXPECT_NE(r.out.find("27 Electric Guitar (clean)"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("A1-E2"), std::string::npos) << r.out;  // the bass's range
  std::istringstream rows(r.out);
  std::string row;
  int playing = 0;
  while (std::getline(rows, row)) playing += row.find("  yes  ") != std::string::npos;
  EXPECT_EQ(playing, 1) << r.out;
}

TEST(CliParts, PartChoosesOthersInTabRenderAndPose) {
  const std::string band = write_band_midi();
  const Result piano = run("tab --format csv --part piano " + band);
  ASSERT_EQ(piano.status, 0) << piano.err;
  EXPECT_EQ(csv_pitches(piano.out), (std::vector<int>{60, 64, 67}));
  const Result two = run("tab --format csv --part 1 --part Lead " + band);
  ASSERT_EQ(two.status, 0) << two.err;
  // Piano and guitar: both have E4 at 0 s, one string plays it once.
  EXPECT_EQ(csv_pitches(two.out), (std::vector<int>{60, 64, 67, 67, 71})) << two.err;
  const Result none = run("tab --part banjo " + band);
  EXPECT_EQ(none.status, 1);
  EXPECT_NE(none.err.find("no part named 'banjo'"), std::string::npos) << none.err;
  const fs::path dir = fs::path(band).parent_path();
  const Result render = run("render --part 1 --rehearse 0 -o " + (dir / "p.wav").string() + " " + band);
  EXPECT_EQ(render.status, 0) << render.err;
  EXPECT_NE(render.err.find("parts: playing 1 'Piano'"), std::string::npos) << render.err;
  const Result pose = run("pose --part 1 --bvh " + (dir / "p.bvh").string() + " " + band);
  EXPECT_EQ(pose.status, 0) << pose.err;
  EXPECT_NE(pose.err.find("parts: playing 1 'Piano'"), std::string::npos) << pose.err;
}

TEST(CliParts, AFileWithoutAGuitarPartPlaysWholeAndSaysSo) {
  const std::string band = write_band_midi();
  const Result r = run("tab --format csv --channel 1 " + band);  // a choice: no line about guitars
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(r.err.find("no guitar part"), std::string::npos) << r.err;
  const Result builtin = run("tab --format csv");
  EXPECT_EQ(builtin.err.find("parts:"), std::string::npos) << builtin.err;
  GTR_REQUIRE_SHARED(edge, "midi-edge");
  const Result chords = run("tab --format csv '" + (edge / "test-multichannel-chords-1.mid").string() + "'");
  ASSERT_EQ(chords.status, 0) << chords.err;
  EXPECT_EQ(std::count(chords.out.begin(), chords.out.end(), '\n'), 25) << "24 notes of three parts and the header";
  EXPECT_NE(chords.err.find("parts: no guitar part (GM programs 24-31, or a track named guitar): playing all 3 parts"),
            std::string::npos)
      << chords.err;
}

// BVH channels continuous on a real piece as `pose` writes it (rehearsed, as users get it): no
// rotation channel steps more than 30 degrees between frames (before issue 21: 180-degree Euler
// flips, 5808 steps over 30 degrees in hvlchoro). The built-in piece: tests/ik/test_bvh.cpp.
TEST(Cli, PoseBvhChannelsAreContinuousOnARealPiece) {
  GTR_REQUIRE_SHARED(dir, "classtab-midi");
  const fs::path out =
      gtr::test::removed_after_a_clean_run(fs::temp_directory_path() / ("gtr_bvh_" + std::to_string(::getpid())));
  const fs::path bvh = out / "ticotico.bvh";
  const Result r = run("pose '" + (dir / "abreu_ticotico.mid").string() + "' --bvh " + bvh.string());
  ASSERT_EQ(r.status, 0) << r.err;
  std::ifstream f(bvh);
  std::stringstream text;
  text << f.rdbuf();
  const gtr::ik::BvhDocument doc = gtr::ik::parse_bvh(text.str(), bvh.string());
  EXPECT_NE(r.err.find("(" + std::to_string(doc.frame_count) + " frames at 60 fps"), std::string::npos) << r.err;
  double worst = 0.0;
  std::string where;
  std::size_t c = 0;
  for (const auto& j : doc.joints)
    for (const auto& ch : j.channels) {
      if (ch.find("rotation") != std::string::npos)
        for (std::size_t k = 1; k < doc.frames.size(); ++k)
          if (std::abs(doc.frames[k][c] - doc.frames[k - 1][c]) > worst)
            worst = std::abs(doc.frames[k][c] - doc.frames[k - 1][c]),
            where = j.name + " " + ch + " frame " + std::to_string(k);
      ++c;
    }
  std::printf("abreu_ticotico: largest channel step %.2f deg (%s)\n", worst, where.c_str());
  EXPECT_LE(worst, 30.0) << where;
}

// A Latin-1 title (ClassTab's own MIDI: "Nuevo M\xe9todo") through render --report: the report is
// JSON a strict UTF-8 parser reads, with the title decoded (it ended with "invalid UTF-8 byte").
TEST(Cli, RenderReportOfALatin1TitleIsUtf8) {
  GTR_REQUIRE_SHARED(dir, "classtab-midi");
  const fs::path out =
      gtr::test::removed_after_a_clean_run(fs::temp_directory_path() / ("gtr_l1_" + std::to_string(::getpid())));
  const fs::path report = out / "r.json";
  const Result r = run("render '" + (dir / "aguado_nuevo_metodo_para_guitarra_p2_s1_c1_l23.mid").string() + "' -o " +
                       (out / "r.wav").string() + " --rate 8000 --rehearse 0 --report " + report.string());
  ASSERT_EQ(r.status, 0) << r.err;
  std::ifstream f(report);
  const auto j = nlohmann::json::parse(f);  // throws on ill-formed UTF-8
  EXPECT_EQ(j.at("title").get<std::string>(), "Nuevo M\xC3\xA9todo para Guitarra - Pt2, S1, Ch1, L23 in A");
}
