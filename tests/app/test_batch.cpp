// `guitarist batch`: every file of every item, skipping what is done, failures recorded while the
// rest go on, shards that add up to the whole, byte-identical reruns, and JAMS notes that are the
// report's sounded notes.
#include <gtest/gtest.h>
#include <signal.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <tuple>
#include <vector>

#include "child_process.h"

namespace fs = std::filesystem;
using gtr::test::ChildOptions;
using gtr::test::ChildResult;
using gtr::test::run_guitarist;

namespace {

// A short melody with a chord every bar: `seed` shifts the pitches so the pieces differ.
std::vector<std::uint8_t> small_midi(int seed, int notes = 12) {
  std::vector<gtr::test::SmfEvent> ev{gtr::test::tempo(0, 500000)};
  std::vector<std::pair<std::uint32_t, std::vector<std::uint8_t>>> offs;
  for (int i = 0; i < notes; ++i) {
    const std::uint32_t t = static_cast<std::uint32_t>(i) * 240;
    const int pitch = 52 + (seed * 3 + i * 5) % 17;
    ev.push_back(gtr::test::note_on(t, pitch));
    if (i % 4 == 0) ev.push_back(gtr::test::note_on(t, pitch - 12));
    ev.push_back(gtr::test::note_off(t + 200, pitch));
    if (i % 4 == 0) ev.push_back(gtr::test::note_off(t + 200, pitch - 12));
  }
  std::stable_sort(ev.begin(), ev.end(), [](const auto& a, const auto& b) { return a.tick < b.tick; });
  return gtr::test::smf_bytes(ev);
}

const char* kTab =
    "e|-----0-------0---|\n"
    "B|---1---1---1---1-|\n"
    "G|-2-------2-------|\n"
    "D|-----------------|\n"
    "A|-3-------3-------|\n"
    "E|-----------------|\n";

// A list of four good inputs (three MIDI, one tab; two share the stem "song") in a fresh folder.
fs::path make_inputs(const std::string& name, std::vector<std::string> extra_lines = {}) {
  const fs::path d = gtr::test::fresh_dir(name);
  fs::create_directories(d / "in" / "sub");
  gtr::test::write_bytes(d / "in" / "song.mid", small_midi(1));
  gtr::test::write_bytes(d / "in" / "sub" / "song.mid", small_midi(2));
  gtr::test::write_bytes(d / "in" / "waltz.mid", small_midi(3));
  std::ofstream(d / "in" / "arpeggio.txt") << kTab;
  std::ofstream list(d / "in" / "list.txt");
  list << "# the test's corpus\nsong.mid\n\nsub/song.mid\nwaltz.mid\n" << (d / "in" / "arpeggio.txt").string() << "\n";
  for (const auto& l : extra_lines) list << l << "\n";
  return d;
}

ChildResult batch(const fs::path& list, const fs::path& out, std::vector<std::string> more = {}) {
  std::vector<std::string> args{"batch", list.string(), "-o", out.string(), "--rehearse", "1"};
  args.insert(args.end(), more.begin(), more.end());
  return run_guitarist(args);
}

// Every file under `dir` (relative path -> bytes), the lock file left out.
std::map<std::string, std::string> tree(const fs::path& dir) {
  std::map<std::string, std::string> t;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.is_regular_file() && e.path().filename() != ".failures.lock")
      t[fs::relative(e.path(), dir).string()] = gtr::test::slurp(e.path());
  return t;
}

std::vector<std::string> lines_starting(const std::string& out, const std::string& word) {
  std::vector<std::string> names;
  std::istringstream in(out);
  for (std::string line; std::getline(in, line);)
    if (line.rfind(word + "\t", 0) == 0)
      names.push_back(line.substr(word.size() + 1, line.find('\t', word.size() + 1) - word.size() - 1));
  return names;
}

const std::vector<std::string> kNames{"song-L2", "song-L4", "waltz", "arpeggio"};

}  // namespace

TEST(Batch, WritesEveryFileOfEveryItemAndASecondRunSkipsThemAll) {
  const fs::path d = make_inputs("batch_all");
  const ChildResult r = batch(d / "in" / "list.txt", d / "out", {"--bvh"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(lines_starting(r.out, "done"), kNames) << r.out;
  for (const std::string& n : kNames) {
    for (const char* ext : {".wav", ".csv", ".report.json", ".jams", ".bvh"}) {
      const fs::path f = d / "out" / n / (n + ext);
      ASSERT_TRUE(fs::is_regular_file(f)) << f;
      EXPECT_GT(fs::file_size(f), 100u) << f;
    }
    EXPECT_TRUE(fs::is_regular_file(d / "out" / n / ".done"));
    EXPECT_EQ(gtr::test::slurp(d / "out" / n / (n + ".csv")).rfind("onset_s,pitch,string,fret,finger", 0), 0u);
  }
  EXPECT_EQ(gtr::test::slurp(d / "out" / "failures.csv"), "item,error\n");
  // No partial folders are left once the items are renamed into place.
  for (const auto& e : fs::directory_iterator(d / "out"))
    EXPECT_EQ(e.path().filename().string().find(".partial"), std::string::npos) << e.path();

  const auto before = tree(d / "out");
  std::map<std::string, fs::file_time_type> mtimes;
  for (const std::string& n : kNames) mtimes[n] = fs::last_write_time(d / "out" / n / (n + ".wav"));
  const ChildResult again = batch(d / "in" / "list.txt", d / "out", {"--bvh"});
  ASSERT_EQ(again.exit_code, 0) << again.err;
  EXPECT_EQ(lines_starting(again.out, "skipped"), kNames) << again.out;
  EXPECT_TRUE(lines_starting(again.out, "done").empty());
  EXPECT_EQ(tree(d / "out"), before);
  for (const std::string& n : kNames) EXPECT_EQ(fs::last_write_time(d / "out" / n / (n + ".wav")), mtimes[n]) << n;

  // Other options are other outputs: nothing is skipped, and a changed input is redone alone.
  gtr::test::write_bytes(d / "in" / "waltz.mid", small_midi(7));
  const ChildResult changed = batch(d / "in" / "list.txt", d / "out", {"--bvh"});
  EXPECT_EQ(lines_starting(changed.out, "done"), std::vector<std::string>{"waltz"}) << changed.out;
  const ChildResult other = batch(d / "in" / "list.txt", d / "out");  // without --bvh
  EXPECT_EQ(lines_starting(other.out, "done"), kNames) << other.out;
}

TEST(Batch, ABrokenInputLandsInFailuresCsvAndTheOthersComplete) {
  const fs::path d = make_inputs("batch_broken", {"broken.mid", "missing.mid"});
  std::ofstream(d / "in" / "broken.mid") << "this is not a MIDI file";
  const ChildResult r = batch(d / "in" / "list.txt", d / "out");
  ASSERT_EQ(r.exit_code, 0) << r.err;  // some items failed, not all: the run goes on and succeeds
  EXPECT_EQ(lines_starting(r.out, "done"), kNames);
  EXPECT_EQ(lines_starting(r.out, "failed"), (std::vector<std::string>{"broken", "missing"}));
  const std::string failures = gtr::test::slurp(d / "out" / "failures.csv");
  std::istringstream in(failures);
  std::vector<std::string> rows;
  for (std::string line; std::getline(in, line);) rows.push_back(line);
  ASSERT_EQ(rows.size(), 3u) << failures;
  EXPECT_EQ(rows[0], "item,error");
  EXPECT_EQ(rows[1].rfind("broken.mid,", 0), 0u) << rows[1];
  EXPECT_NE(rows[1].find("MThd"), std::string::npos) << rows[1];  // the reader's own one line
  EXPECT_EQ(rows[2].rfind("missing.mid,", 0), 0u) << rows[2];
  EXPECT_FALSE(fs::exists(d / "out" / "broken"));
  for (const std::string& n : kNames) EXPECT_TRUE(fs::is_regular_file(d / "out" / n / ".done")) << n;

  // Fixed, the item is done on the next run and leaves failures.csv.
  gtr::test::write_bytes(d / "in" / "broken.mid", small_midi(5));
  const ChildResult fixed = batch(d / "in" / "list.txt", d / "out");
  EXPECT_EQ(lines_starting(fixed.out, "done"), std::vector<std::string>{"broken"}) << fixed.out;
  EXPECT_EQ(gtr::test::slurp(d / "out" / "failures.csv").find("broken.mid,"), std::string::npos);

  // Every item failing is the one failure of the run's status; a bad --shard is a usage error.
  std::ofstream(d / "in" / "bad.txt") << "missing.mid\n";
  EXPECT_EQ(batch(d / "in" / "bad.txt", d / "out2").exit_code, 1);
  const ChildResult usage = batch(d / "in" / "list.txt", d / "out3", {"--shard", "2/2"});
  EXPECT_EQ(usage.exit_code, 2);
  EXPECT_NE(usage.err.find("--shard"), std::string::npos) << usage.err;
}

TEST(Batch, ShardsTogetherGiveTheSameBytesAsTheWholeAndRunsAreByteIdentical) {
  const fs::path d = make_inputs("batch_shards", {"missing.mid"});
  const ChildResult whole = batch(d / "in" / "list.txt", d / "whole");
  ASSERT_EQ(whole.exit_code, 0) << whole.err;
  const ChildResult again = batch(d / "in" / "list.txt", d / "again");
  ASSERT_EQ(again.exit_code, 0) << again.err;
  const ChildResult s1 = batch(d / "in" / "list.txt", d / "sharded", {"--shard", "1/2"});
  const ChildResult s0 = batch(d / "in" / "list.txt", d / "sharded", {"--shard", "0/2"});
  ASSERT_EQ(s0.exit_code, 0) << s0.err;
  ASSERT_EQ(s1.exit_code, 0) << s1.err;
  EXPECT_EQ(lines_starting(s0.out, "done"), (std::vector<std::string>{"song-L2", "waltz"}));
  EXPECT_EQ(lines_starting(s1.out, "done"), (std::vector<std::string>{"song-L4", "arpeggio"}));
  const auto t = tree(d / "whole");
  EXPECT_EQ(t.size(),
            4u * 5u + 2u);  // 4 items of 4 files and a status, failures.csv, the failure record
  EXPECT_EQ(tree(d / "again"), t);
  EXPECT_EQ(tree(d / "sharded"), t);
}

TEST(Batch, TheJamsNotesAreTheReportsSoundedNotes) {
  const fs::path d = make_inputs("batch_jams");
  ASSERT_EQ(batch(d / "in" / "list.txt", d / "out").exit_code, 0);
  for (const std::string& n : kNames) {
    const auto jams = nlohmann::json::parse(gtr::test::slurp(d / "out" / n / (n + ".jams")));
    const auto report = nlohmann::json::parse(gtr::test::slurp(d / "out" / n / (n + ".report.json")));
    using Sounded = std::tuple<int, double, int>;  // data_source, time, pitch
    std::multiset<Sounded> from_report, from_jams;
    for (const auto& e : report["notes"])
      if (!e["sounded_pitch"].is_null())
        from_report.insert(
            {6 - e["string"].get<int>(), e["sounded_onset_s"].get<double>(), e["sounded_pitch"].get<int>()});
    ASSERT_EQ(jams["annotations"].size(), 6u);
    for (std::size_t s = 0; s < 6; ++s) {
      const auto& a = jams["annotations"][s];
      EXPECT_EQ(a["namespace"], "note_midi");
      EXPECT_EQ(a["annotation_metadata"]["data_source"], std::to_string(s));
      for (const auto& o : a["data"]) {
        from_jams.insert({static_cast<int>(s), o["time"].get<double>(), o["value"].get<int>()});
        EXPECT_GT(o["duration"].get<double>(), 0.0);
      }
    }
    EXPECT_FALSE(from_report.empty()) << n;
    EXPECT_EQ(from_jams, from_report) << n;
    // The fingering of every note, as the report plans it, and the file's metadata.
    const auto& fingering = jams["sandbox"]["guitarist"]["fingering"];
    ASSERT_EQ(fingering.size(), report["notes"].size()) << n;
    for (std::size_t i = 0; i < fingering.size(); ++i)
      for (const char* key : {"string", "fret", "finger", "pitch"})
        EXPECT_EQ(fingering[i][key], report["notes"][i][key]) << n << " " << i;
    EXPECT_GT(jams["file_metadata"]["duration"].get<double>(), 0.0);
    EXPECT_EQ(jams["sandbox"]["guitarist"]["metadata"]["tuning"], "E2,A2,D3,G3,B3,E4");
  }
}

TEST(Batch, AnInterruptedRunLeavesNoHalfItemAndTheRerunCompletesIt) {
  const fs::path d = make_inputs("batch_interrupted");
  gtr::test::write_bytes(d / "in" / "song.mid", small_midi(1, 400));  // long enough to be caught rendering
  ChildOptions o;
  o.signal = SIGTERM;
  o.when = [&] {
    std::error_code ec;
    for (const auto& e : fs::directory_iterator(d / "out", ec))
      if (e.path().filename().string().find(".partial") != std::string::npos) return true;
    return false;
  };
  const ChildResult killed =
      run_guitarist({"batch", (d / "in" / "list.txt").string(), "-o", (d / "out").string(), "--rehearse", "1"}, o);
  EXPECT_NE(killed.exit_code, 0) << killed.err;
  for (const std::string& n : kNames)  // an item's folder is there whole or not at all
    EXPECT_TRUE(!fs::exists(d / "out" / n) || fs::is_regular_file(d / "out" / n / ".done")) << n;
  const ChildResult rerun = batch(d / "in" / "list.txt", d / "out");
  ASSERT_EQ(rerun.exit_code, 0) << rerun.err;
  for (const std::string& n : kNames) EXPECT_TRUE(fs::is_regular_file(d / "out" / n / ".done")) << n;
  for (const auto& e : fs::directory_iterator(d / "out"))  // the dead run's partial folder is cleared
    EXPECT_EQ(e.path().filename().string().find(".partial"), std::string::npos) << e.path();
  ASSERT_EQ(batch(d / "in" / "list.txt", d / "clean").exit_code, 0);
  EXPECT_EQ(tree(d / "out"), tree(d / "clean"));
}

#ifdef GTR_WITH_RENDER
TEST(Batch, VideoWritesTheAnimatedGuitaristAndIsByteIdenticalOnARerun) {
  if (!std::getenv("DISPLAY")) GTEST_SKIP() << "no display (scripts/test.sh runs the suite under xvfb-run)";
  const fs::path d = gtr::test::fresh_dir("batch_video");
  gtr::test::write_bytes(d / "tune.mid", small_midi(4, 8));
  std::ofstream(d / "list.txt") << "tune.mid\n";
  const std::vector<std::string> video{"--video", "--resolution", "160x90", "--fps", "10"};
  const ChildResult r = batch(d / "list.txt", d / "a", video);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string mp4 = gtr::test::slurp(d / "a" / "tune" / "tune.mp4");
  ASSERT_GT(mp4.size(), 1000u);
  EXPECT_EQ(mp4.substr(4, 4), "ftyp");  // an ISO media file
  EXPECT_NE(gtr::test::slurp(d / "a" / "tune" / ".done").find("tune.mp4"), std::string::npos);
  ASSERT_EQ(batch(d / "list.txt", d / "b", video).exit_code, 0);
  EXPECT_EQ(tree(d / "a"), tree(d / "b"));
  EXPECT_EQ(lines_starting(batch(d / "list.txt", d / "a", video).out, "skipped"), std::vector<std::string>{"tune"});
}
#endif
