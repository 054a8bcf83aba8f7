// Clean failure of every command, run as a child process: unknown options, missing and unreadable
// inputs, a directory where a file was expected, an output folder that does not exist, a full disk
// (a file-size limit in the child: writes fail with EFBIG, as on a full disk) and SIGINT/SIGTERM
// during `render`. Each must end with a one-line message naming the file (or option), a non-zero
// exit, and nothing left under the output's name or as a temporary.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <string>
#include <vector>

#include "child_process.h"
#include "slowdown.h"

namespace fs = std::filesystem;
using gtr::test::ChildOptions;
using gtr::test::ChildResult;
using gtr::test::fresh_dir;
using gtr::test::run_guitarist;
using gtr::test::timing_slowdown;

namespace {

bool contains(const std::string& s, const std::string& what) { return s.find(what) != std::string::npos; }

std::vector<std::string> entries(const fs::path& dir) {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

// The one-line error: exit code non-zero, not killed, exactly one line on stderr after any warnings,
// starting "guitarist:" and naming `what`.
void expect_clean_failure(const ChildResult& r, const std::string& what) {
  EXPECT_FALSE(r.timed_out);
  EXPECT_EQ(r.term_signal, 0) << "killed by signal " << r.term_signal << "\n" << r.err;
  EXPECT_GT(r.exit_code, 0) << r.err;
  std::string last = r.err;
  while (!last.empty() && last.back() == '\n') last.pop_back();
  last = last.substr(last.rfind('\n') == std::string::npos ? 0 : last.rfind('\n') + 1);
  EXPECT_EQ(last.rfind("guitarist: ", 0), 0u) << r.err;
  EXPECT_FALSE(contains(last, "warning")) << "the last line should be the error:\n" << r.err;
  EXPECT_TRUE(contains(last, what)) << "'" << what << "' not named in: " << last;
  // No crash report, sanitizer report or uncaught exception anywhere on stderr.
  for (const char* bad : {"Sanitizer", "runtime error:", "terminate called", "Aborted", "Segmentation"})
    EXPECT_FALSE(contains(r.err, bad)) << r.err;
}

// A short valid MIDI file: a C major scale, one note per quarter at 120 bpm.
fs::path small_midi(const fs::path& dir, int notes = 8) {
  using namespace gtr::test;
  std::vector<SmfEvent> ev;
  const int scale[] = {60, 62, 64, 65, 67, 69, 71, 72};
  for (int i = 0; i < notes; ++i) {
    const auto t = static_cast<std::uint32_t>(i * 480);
    ev.push_back(note_on(t, scale[i % 8]));
    ev.push_back(note_off(t + 400, scale[i % 8]));
  }
  const fs::path p = dir / "scale.mid";
  write_bytes(p, smf_bytes(ev));
  return p;
}

// Audio for compare: the built-in piece rendered once per test binary.
fs::path reference_wav() {
  static const fs::path p = [] {
    const fs::path dir = fresh_dir("refwav");
    const fs::path wav = dir / "ref.wav";
    const ChildResult r = run_guitarist({"render", "--performance", "ideal", "-o", wav.string()});
    EXPECT_EQ(r.exit_code, 0) << r.err;
    return wav;
  }();
  return p;
}

// Every command with its input arguments; `in` stands for the input file.
struct Command {
  std::string name;
  std::vector<std::string> before;  // arguments before the input
  std::vector<std::string> after;   // arguments after it
};

std::vector<std::string> args_of(const Command& c, const std::string& in) {
  std::vector<std::string> a{c.name};
  a.insert(a.end(), c.before.begin(), c.before.end());
  a.push_back(in);
  a.insert(a.end(), c.after.begin(), c.after.end());
  return a;
}

// Commands that read a score file; play fails on the file before it opens any audio device.
std::vector<Command> score_commands(const fs::path& out_dir) {
  return {{"tab", {}, {}},
          {"render", {}, {"-o", (out_dir / "x.wav").string()}},
          {"play", {}, {"--audio-api", "dummy", "--no-window", "--quiet"}},
          {"pose", {}, {"--bvh", (out_dir / "x.bvh").string()}},
          {"compare", {reference_wav().string()}, {}}};
}

}  // namespace

// ---- unknown options: every command ------------------------------------------------------------

class UnknownOption : public testing::TestWithParam<std::string> {};

TEST_P(UnknownOption, IsOneLineNamingItWithExit2) {
  const ChildResult r = run_guitarist({GetParam(), "--no-such-option"});
  expect_clean_failure(r, "--no-such-option");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.lines_of_err(), 1) << r.err;
}

INSTANTIATE_TEST_SUITE_P(Fail, UnknownOption,
                         testing::Values("tab", "render", "play", "live", "compare", "eval", "pose"));

TEST(Fail, UnknownCommandIsOneLine) {
  const ChildResult r = run_guitarist({"strum"});
  expect_clean_failure(r, "strum");
  EXPECT_EQ(r.lines_of_err(), 1);
}

// ---- inputs: missing, unreadable, a directory ------------------------------------------------

TEST(Fail, MissingInputIsNamedByEveryCommand) {
  const fs::path dir = fresh_dir("missing");
  const std::string missing = (dir / "no_such_song.mid").string();
  for (const Command& c : score_commands(dir)) {
    SCOPED_TRACE(c.name);
    expect_clean_failure(run_guitarist(args_of(c, missing)), missing);
  }
  const std::string wav = (dir / "no_such_take.wav").string();
  expect_clean_failure(run_guitarist({"compare", wav, small_midi(dir).string()}), wav);
  expect_clean_failure(run_guitarist({"eval", (dir / "no_such_folder").string()}), "no_such_folder");
  EXPECT_EQ(entries(dir), std::vector<std::string>{"scale.mid"});
}

TEST(Fail, UnreadableInputIsNamedByEveryCommand) {
  const fs::path dir = fresh_dir("unreadable");
  const fs::path mid = small_midi(dir);
  ::chmod(mid.c_str(), 0);  // root reads it anyway: the child runs as nobody (uid 65534) then
  ChildOptions o;
  o.as_nobody = true;
  for (const Command& c : score_commands(dir)) {
    SCOPED_TRACE(c.name);
    expect_clean_failure(run_guitarist(args_of(c, mid.string()), o), mid.string());
  }
  const fs::path wav = dir / "take.wav";
  fs::copy_file(reference_wav(), wav);
  ::chmod(wav.c_str(), 0);
  ::chmod(mid.c_str(), 0644);
  expect_clean_failure(run_guitarist({"compare", wav.string(), mid.string()}, o), wav.string());
  EXPECT_EQ(entries(dir), (std::vector<std::string>{"scale.mid", "take.wav"}));
}

TEST(Fail, ADirectoryWhereAFileWasExpected) {
  const fs::path dir = fresh_dir("isdir");
  const fs::path fake = dir / "song.mid";
  fs::create_directory(fake);
  for (const Command& c : score_commands(dir)) {
    SCOPED_TRACE(c.name);
    expect_clean_failure(run_guitarist(args_of(c, fake.string())), fake.string());
  }
  const fs::path fake_wav = dir / "take.wav";
  fs::create_directory(fake_wav);
  expect_clean_failure(run_guitarist({"compare", fake_wav.string(), reference_wav().string()}), fake_wav.string());
  const fs::path tab = dir / "song.txt";
  fs::create_directory(tab);
  expect_clean_failure(run_guitarist({"tab", tab.string()}), tab.string());
  // eval wants a folder: a file is refused.
  const fs::path mid = small_midi(dir);
  expect_clean_failure(run_guitarist({"eval", mid.string()}), mid.string());
  // An output that is a directory.
  const fs::path out = dir / "out.wav";
  fs::create_directory(out);
  expect_clean_failure(run_guitarist({"render", mid.string(), "-o", out.string()}), out.string());
  EXPECT_TRUE(fs::is_directory(out));
}

// ---- outputs: a folder that does not exist ---------------------------------------------------

TEST(Fail, OutputFolderThatDoesNotExistIsRefusedBeforeTheWork) {
  const fs::path dir = fresh_dir("nofolder");
  const std::string mid = small_midi(dir).string();
  const std::string gone = (dir / "gone").string();
  const std::vector<std::vector<std::string>> cases = {
      {"tab", mid, "-o", gone + "/x.txt"},
      {"render", mid, "-o", gone + "/x.wav"},
      {"render", mid, "-o", gone + "/x.mp4"},
      {"render", mid, "-o", (dir / "x.wav").string(), "--report", gone + "/r.json"},
      {"play", mid, "--audio-api", "dummy", "--no-window", "--quiet", "--report", gone + "/r.json"},
      {"pose", mid, "--bvh", gone + "/x.bvh"},
      {"compare", reference_wav().string(), mid, "--report", gone + "/r.html"},
      {"live", "--audio-api", "dummy", "--no-window", "--record", gone + "/take.wav"},
      {"live", "--audio-api", "dummy", "--no-window", "--report", gone + "/live.json"},
  };
  for (const auto& args : cases) {
    SCOPED_TRACE(args[0] + " " + args.back());
    ChildOptions quick;
    quick.timeout_s = 60;
    const ChildResult r = run_guitarist(args, quick);
    expect_clean_failure(r, args.back());
    EXPECT_TRUE(contains(r.err, "does not exist")) << r.err;
  }
  EXPECT_EQ(entries(dir), std::vector<std::string>{"scale.mid"});
}

// ---- a full disk ------------------------------------------------------------------------------

// Each writer must report the failed write (naming the output) and leave neither the output nor
// its temporary behind. 4 kB is more than the input needs and less than any output.
TEST(Fail, FullDiskLeavesNothingBehind) {
  const fs::path dir = fresh_dir("full");
  const std::string mid = small_midi(dir, 64).string();
  const std::vector<std::vector<std::string>> cases = {
      {"tab", mid, "--format", "json", "-o", (dir / "x.json").string()},
      {"render", mid, "-o", (dir / "x.wav").string()},
      {"pose", mid, "--bvh", (dir / "x.bvh").string()},
      {"compare", reference_wav().string(), mid, "--report", (dir / "r.html").string()},
  };
  ChildOptions o;
  o.file_size_limit_bytes = 4096;
  for (const auto& args : cases) {
    SCOPED_TRACE(args[0]);
    const ChildResult r = run_guitarist(args, o);
    expect_clean_failure(r, args.back());
    EXPECT_EQ(entries(dir), std::vector<std::string>{"scale.mid"});
  }
  // `play --report` sounds at once and writes the report once the piece is performed: the full
  // disk stops it there, or, with no audio output to play on, the audio's error comes first.
  const std::string report = (dir / "r.json").string();
  const ChildResult r =
      run_guitarist({"play", mid, "--audio-api", "dummy", "--no-window", "--quiet", "--report", report}, o);
  const bool no_audio = contains(r.err, "audio API") || contains(r.err, "no audio output");
  expect_clean_failure(r, no_audio ? "audio" : report);
  EXPECT_EQ(entries(dir), std::vector<std::string>{"scale.mid"});
}

TEST(Fail, FullDiskDuringAVideoLeavesNothingBehind) {
#ifndef GTR_WITH_RENDER
  GTEST_SKIP() << "built without the render stage";
#endif
  if (!std::getenv("DISPLAY")) GTEST_SKIP() << "no display (scripts/test.sh runs the suite under xvfb-run)";
  const fs::path dir = fresh_dir("fullvideo");
  const std::string mid = small_midi(dir, 16).string();
  const std::string out = (dir / "x.mp4").string();
  ChildOptions o;
  o.file_size_limit_bytes = 16384;  // the temporary WAV or ffmpeg's output runs into it
  const ChildResult r = run_guitarist({"render", mid, "-o", out, "--resolution", "160x90", "--fps", "10"}, o);
  expect_clean_failure(r, out);
  EXPECT_EQ(entries(dir), std::vector<std::string>{"scale.mid"});
}

// ---- interrupted renders ----------------------------------------------------------------------

namespace {

// A piece long enough that the render is still running when the signal comes: `minutes` of
// eighth notes over two octaves.
fs::path long_midi(const fs::path& dir, int minutes) {
  using namespace gtr::test;
  std::vector<SmfEvent> ev;
  const int notes = minutes * 60 * 4;  // 4 per second at 120 bpm
  for (int i = 0; i < notes; ++i) {
    const auto t = static_cast<std::uint32_t>(i * 240);
    const int pitch = 52 + (i * 5) % 24;
    ev.push_back(note_on(t, pitch));
    ev.push_back(note_off(t + 200, pitch));
  }
  const fs::path p = dir / "long.mid";
  write_bytes(p, smf_bytes(ev));
  return p;
}

bool any_temporary(const fs::path& dir) {
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().filename().string().rfind('.', 0) == 0) return true;
  return false;
}

void expect_interrupted(const ChildResult& r, int sig, const fs::path& dir, const std::string& out) {
  EXPECT_FALSE(r.timed_out);
  EXPECT_EQ(r.exit_code, 128 + sig) << r.err;
  std::string last = r.err.substr(
      r.err.rfind('\n', r.err.size() - 2) == std::string::npos ? 0 : r.err.rfind('\n', r.err.size() - 2) + 1);
  EXPECT_TRUE(contains(last, "interrupted")) << r.err;
  EXPECT_TRUE(contains(last, out)) << r.err;
  EXPECT_EQ(entries(dir), std::vector<std::string>{"long.mid"}) << "left behind after the signal";
}

}  // namespace

// The signal lands while the WAV's temporary is being written: the handler must remove it.
TEST(Fail, SigintWhileTheWavIsWrittenLeavesNothing) {
  const fs::path dir = fresh_dir("sigint_wav");
  const std::string mid = long_midi(dir, 20).string();
  const std::string out = (dir / "x.wav").string();
  ChildOptions o;
  o.signal = SIGINT;
  o.when = [&] { return any_temporary(dir); };
  const ChildResult r = run_guitarist({"render", mid, "-o", out, "--performance", "ideal"}, o);
  expect_interrupted(r, SIGINT, dir, out);
}

// The signal lands during the work, before any output exists.
TEST(Fail, SigtermDuringTheWorkLeavesNothing) {
  const fs::path dir = fresh_dir("sigterm_wav");
  const std::string mid = long_midi(dir, 20).string();
  const std::string out = (dir / "x.wav").string();
  ChildOptions o;
  o.signal = SIGTERM;
  const auto start = std::chrono::steady_clock::now();
  // 300 ms: past start-up (the output is named by then), long before a 20-minute render ends.
  const auto after = std::chrono::milliseconds(static_cast<long>(300 * timing_slowdown()));
  o.when = [&] { return std::chrono::steady_clock::now() - start > after; };
  const ChildResult r = run_guitarist({"render", mid, "-o", out}, o);
  expect_interrupted(r, SIGTERM, dir, out);
}

// A video: the signal comes once ffmpeg's temporary output has data.
void interrupt_video(int sig) {
  if (!std::getenv("DISPLAY")) GTEST_SKIP() << "no display (scripts/test.sh runs the suite under xvfb-run)";
  const fs::path dir = fresh_dir(sig == SIGINT ? "sigint_mp4" : "sigterm_mp4");
  const std::string mid = long_midi(dir, 2).string();
  const std::string out = (dir / "x.mp4").string();
  ChildOptions o;
  o.signal = sig;
  o.when = [&] {
    for (const auto& e : fs::directory_iterator(dir)) {
      const std::string n = e.path().filename().string();
      std::error_code ec;
      if (n.rfind(".x.mp4.tmp", 0) == 0 && n.find(".log") == std::string::npos && n.find(".wav") == std::string::npos &&
          fs::file_size(e.path(), ec) > 0)
        return true;
    }
    return false;
  };
  const ChildResult r =
      run_guitarist({"render", mid, "-o", out, "--resolution", "160x90", "--fps", "10", "--performance", "ideal"}, o);
  expect_interrupted(r, sig, dir, out);
  // ffmpeg, in the same process group, may outlive us by a moment: it must not recreate anything.
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  EXPECT_EQ(entries(dir), std::vector<std::string>{"long.mid"});
}

TEST(Fail, SigintDuringAVideoLeavesNothing) {
#ifndef GTR_WITH_RENDER
  GTEST_SKIP() << "built without the render stage";
#endif
  interrupt_video(SIGINT);
}

TEST(Fail, SigtermDuringAVideoLeavesNothing) {
#ifndef GTR_WITH_RENDER
  GTEST_SKIP() << "built without the render stage";
#endif
  interrupt_video(SIGTERM);
}
