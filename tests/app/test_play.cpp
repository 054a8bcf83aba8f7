// `guitarist play` end to end on a private dummy JACK server: the real-time path (the audio thread,
// the transport, the SPSC hand-off) runs to the end of a short piece, and a SIGINT stops it cleanly.
// The TSan job (scripts/sanitize.sh tsan) runs these.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "child_process.h"
#include "jack_server.h"

namespace fs = std::filesystem;
using namespace gtr::test;

namespace {

fs::path short_piece(const fs::path& dir, int notes) {
  std::vector<SmfEvent> ev;
  for (int i = 0; i < notes; ++i) {
    const auto t = static_cast<std::uint32_t>(i * 240);  // eighths at 120 bpm
    ev.push_back(note_on(t, 52 + (i * 3) % 17));
    ev.push_back(note_off(t + 200, 52 + (i * 3) % 17));
  }
  const fs::path p = dir / "short.mid";
  write_bytes(p, smf_bytes(ev));
  return p;
}

}  // namespace

TEST(PlayJack, PlaysAShortPieceToTheEnd) {
  JackServer jack{256};
  ASSERT_TRUE(jack.ok()) << "jackd -d dummy did not start (Debian: jackd2)";
  const fs::path dir = fresh_dir("play_end");
  const std::string mid = short_piece(dir, 8).string();  // 2 s
  ChildOptions o;
  o.timeout_s = 120;
  const ChildResult r = run_guitarist({"play", mid, "--audio-api", "jack", "--no-window", "--quiet"}, o);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("guitarist: played 8 notes through"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("; stopped"), std::string::npos) << r.err;
}

// With its window (a display: ctest runs under xvfb-run): the picture follows the stream as the
// sound does, so the hands' hits of the performed notes are reported, and it plays to the end.
TEST(PlayJack, WithItsWindowPlaysTheStreamToTheEnd) {
  if (!std::getenv("DISPLAY")) GTEST_SKIP() << "no display (run under xvfb-run)";
  JackServer jack{256};
  ASSERT_TRUE(jack.ok()) << "jackd -d dummy did not start (Debian: jackd2)";
  const fs::path dir = fresh_dir("play_window");
  const std::string mid = short_piece(dir, 8).string();  // 2 s
  ChildOptions o;
  o.timeout_s = 120;
  const ChildResult r = run_guitarist({"play", mid, "--audio-api", "jack", "--quiet"}, o);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("guitarist: the hands hit 8 of the notes performed (8 in the piece)"), std::string::npos)
      << r.err;
  EXPECT_NE(r.err.find("guitarist: played 8 notes through"), std::string::npos) << r.err;
}

TEST(PlayJack, SigintStopsItCleanly) {
  JackServer jack{256};
  ASSERT_TRUE(jack.ok()) << "jackd -d dummy did not start (Debian: jackd2)";
  const fs::path dir = fresh_dir("play_sigint");
  const std::string mid = short_piece(dir, 400).string();  // 100 s: stopped long before the end
  ChildOptions o;
  o.timeout_s = 120;
  o.signal = SIGINT;
  const auto start = std::chrono::steady_clock::now();
  bool playing = false;
  o.when = [&] {
    // Once the child has got past the pipeline (a few seconds under the sanitizers) and plays.
    if (!playing) playing = std::chrono::steady_clock::now() - start > std::chrono::seconds(8);
    return playing;
  };
  const ChildResult r = run_guitarist({"play", mid, "--audio-api", "jack", "--no-window", "--quiet"}, o);
  EXPECT_EQ(r.term_signal, 0) << r.err;
  EXPECT_NE(r.err.find("; stopped"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("guitarist: played 400 notes"), std::string::npos) << r.err;
}

// The JACK server dies under a playing piece: `play` says so in one line and exits non-zero at
// once (it used to wait for ever on the dead stream's clock). The message is guitarist's own:
// RtAudio's shutdown handler, which cancels the thread printing its own notice and can leave
// std::cerr failed or end the program, must not run.
TEST(PlayJack, KillingTheJackServerEndsItWithAClearMessage) {
  JackServer jack{256};
  ASSERT_TRUE(jack.ok()) << "jackd -d dummy did not start (Debian: jackd2)";
  const fs::path dir = fresh_dir("play_jack_gone");
  const std::string mid = short_piece(dir, 400).string();  // 100 s
  ChildOptions o;
  o.timeout_s = 120;
  const auto start = std::chrono::steady_clock::now();
  std::chrono::steady_clock::time_point killed_at;
  bool killed = false;
  o.when = [&] {
    // Once the child has got past the pipeline (a few seconds under the sanitizers) and plays.
    if (!killed && std::chrono::steady_clock::now() - start > std::chrono::seconds(8)) {
      jack.stop();
      killed = true;
      killed_at = std::chrono::steady_clock::now();
    }
    return killed;
  };
  const ChildResult r = run_guitarist({"play", mid, "--audio-api", "jack", "--no-window", "--quiet"}, o);
  const double after_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - killed_at).count();
  ASSERT_TRUE(killed);
  EXPECT_FALSE(r.timed_out) << "play kept running without its JACK server\n" << r.err;
  EXPECT_EQ(r.exit_code, 1) << "signal " << r.term_signal << "\n" << r.err;
  EXPECT_NE(r.err.find("the audio stream stopped (jack: the JACK server is gone) at "), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("RtApiJack: the Jack server is shutting down"), std::string::npos) << r.err;
  EXPECT_LT(after_s, 10.0) << r.err;
}

// The audio ports carry the names patchbays and session managers expect, "guitarist:out_left" and
// "guitarist:out_right", not RtAudio's "outport 0" / "outport 1" (issue 21); listed by jack_lsp
// (jackd2) while the piece plays.
TEST(PlayJack, AudioPortsAreNamedOutLeftAndOutRight) {
  JackServer jack{256};
  ASSERT_TRUE(jack.ok()) << "jackd -d dummy did not start (Debian: jackd2)";
  if (std::system("command -v jack_lsp >/dev/null 2>&1") != 0)
    GTEST_SKIP() << "jack_lsp not installed (Debian: jackd2)";
  const fs::path dir = fresh_dir("play_ports");
  const std::string mid = short_piece(dir, 400).string();  // 100 s: stopped once the ports are seen
  const fs::path listing = dir / "ports.txt";
  ChildOptions o;
  o.timeout_s = 120;
  o.signal = SIGINT;
  std::string ports;
  // RtAudio registers "outport 0", "outport 1" one by one and we rename them as soon as it has: a
  // listing taken in between shows RtAudio's names. Stop once both are renamed, or 5 s after the
  // first port appeared (then the checks below say what is wrong).
  std::optional<std::chrono::steady_clock::time_point> first_seen;
  o.when = [&] {
    if (std::system(("jack_lsp > '" + listing.string() + "' 2>/dev/null").c_str()) != 0) return false;
    ports = slurp(listing);
    if (ports.find("guitarist:") == std::string::npos) return false;
    if (!first_seen) first_seen = std::chrono::steady_clock::now();
    const bool renamed = ports.find("guitarist:out_left\n") != std::string::npos &&
                         ports.find("guitarist:out_right\n") != std::string::npos &&
                         ports.find("outport") == std::string::npos;
    return renamed || std::chrono::steady_clock::now() - *first_seen > std::chrono::seconds(5);
  };
  const ChildResult r = run_guitarist({"play", mid, "--audio-api", "jack", "--no-window", "--quiet"}, o);
  EXPECT_EQ(r.term_signal, 0) << r.err;
  EXPECT_NE(ports.find("guitarist:out_left\n"), std::string::npos) << ports;
  EXPECT_NE(ports.find("guitarist:out_right\n"), std::string::npos) << ports;
  EXPECT_EQ(ports.find("outport"), std::string::npos) << ports;
}
