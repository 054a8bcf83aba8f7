// `guitarist live` end to end over a private dummy JACK server, with real parts: the built command
// as a child process, a melody played into its MIDI port by another JACK client, its audio recorded
// by a JACK client of the test and analysed for pitch; stopped by SIGINT; the --record and --report
// files checked. Also: a hand shift past --max-delay is heard as the wrong note, and killing the
// JACK server ends the command with a clear message and the recording so far.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "gtr/core/score.h"
#include "gtr/fingering/handrix.h"
#include "gtr/midi/smf_reader.h"
#include "gtr/perform/live_performer.h"
#include "gtr/synth/wav_file.h"
#include "jack_server.h"
#include "live_rig.h"
#include "never_destroyed.h"

using namespace gtr;
using namespace std::chrono_literals;
namespace fs = std::filesystem;

namespace {

struct Scratch {
  fs::path dir;
  Scratch() {
    dir = fs::temp_directory_path() / ("gtr_live_" + std::to_string(::getpid()) + "_" +
                                       ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir);
    fs::create_directories(dir);
  }
  ~Scratch() { fs::remove_all(dir); }
  std::string operator/(const std::string& name) const { return (dir / name).string(); }
};

nlohmann::json read_json(const std::string& path) {
  std::ifstream in(path);
  return nlohmann::json::parse(in);
}

struct Played {
  int pitch;
  std::size_t frame;  // recorder frame count when the note-on was sent
};

// Plays `melody` (each note `step` long, released 40 ms before the next), returning when each
// note-on went out on the recorder's clock. Paced by JACK's clock, not the wall clock: a --sync
// server waits for its slowest client, so on a loaded machine or under a sanitizer its frames can
// fall far behind (seen under TSan: two notes sent 250 ms apart came 40 ms apart in the audio).
std::vector<Played> play(RtMidiOut& keyboard, const test::JackRecorder& rec, const std::vector<int>& melody,
                         std::chrono::milliseconds step = 250ms) {
  std::vector<Played> sent;
  const auto frames_in = [&](std::chrono::milliseconds t) {
    return static_cast<std::size_t>(static_cast<double>(t.count()) * 1e-3 * rec.rate());
  };
  for (int p : melody) {
    std::vector<unsigned char> on{0x90, static_cast<unsigned char>(p), 96};
    sent.push_back({p, rec.frames()});
    keyboard.sendMessage(&on);
    std::this_thread::sleep_for(step - 40ms);
    rec.wait_for(sent.back().frame + frames_in(step - 40ms));
    std::vector<unsigned char> off{0x80, static_cast<unsigned char>(p), 0};
    keyboard.sendMessage(&off);
    std::this_thread::sleep_for(40ms);
    rec.wait_for(sent.back().frame + frames_in(step));
  }
  return sent;
}

// The onset of the note sent at `frame`: the first loud sample after a quiet stretch within 150 ms
// of `frame` (a loaded machine delays a note-on sent by an RtMidi client by a few cycles), or
// `frame` itself when there is none.
std::size_t note_onset(const std::vector<float>& x, std::size_t frame, std::size_t end) {
  for (std::size_t j = std::max<std::size_t>(frame, 240); j < frame + 7200 && j < end; ++j)
    if (std::abs(x[j]) > 0.01f && test::rms(x, j - 240, 240) < 0.003) return j;
  return frame;
}

// The pitch heard 25..110 ms into the note sent at `frame`.
// With `find_onset` false, 25..110 ms after `frame` itself.
double heard_midi(const test::JackRecorder& rec, std::size_t frame, double* level = nullptr, bool find_onset = true) {
  const std::vector<float>& x = rec.samples();
  // Everything read below (the onset search, the window, YIN's lags) lies within 0.4 s of `frame`.
  EXPECT_TRUE(rec.wait_for(frame + static_cast<std::size_t>(0.4 * rec.rate()))) << "the JACK clock stood still";
  const std::size_t from =
      (find_onset ? note_onset(x, frame, rec.frames()) : frame) + static_cast<std::size_t>(0.025 * rec.rate());
  const std::size_t n = static_cast<std::size_t>(0.085 * rec.rate());
  if (level) *level = test::rms(x, from, n);
  const double hz = test::yin_hz(x, from, n, rec.rate());
  return hz > 0 ? test::hz_to_midi(hz) : 0.0;
}

struct LiveRun {
  test::JackServer jack{64};
  Scratch scratch;
  std::unique_ptr<test::Child> live;
  std::unique_ptr<test::JackRecorder> rec;
  std::unique_ptr<RtMidiOut> keyboard;

  // Starts `guitarist live` with `extra` options; connects the recorder and the keyboard.
  ::testing::AssertionResult start(std::vector<std::string> extra, bool window = false) {
    if (!jack.ok()) return ::testing::AssertionFailure() << "jackd -d dummy did not start (Debian: jackd2)";
    std::vector<std::string> args{test::guitarist_binary(), "live", "--midi-api", "jack", "--audio-api", "jack"};
    if (!window) args.push_back("--no-window");
    args.insert(args.end(), extra.begin(), extra.end());
    live = std::make_unique<test::Child>(args, scratch / "stderr.txt");
    if (!live->started()) return ::testing::AssertionFailure() << "cannot start " << args[0];
    rec = std::make_unique<test::JackRecorder>();
    if (!rec->ok()) return ::testing::AssertionFailure() << "recorder client";
    if (!rec->connect_from("guitarist:out_left"))
      return ::testing::AssertionFailure() << "no guitarist:out_left; stderr: " << live->stderr_text();
    keyboard = std::make_unique<RtMidiOut>(RtMidi::UNIX_JACK, "gtr_test_keyboard");
    if (!test::open_port_named(*keyboard, "guitarist", "midi_in"))
      return ::testing::AssertionFailure() << "no guitarist MIDI input port; stderr: " << live->stderr_text();
    // Ready when it says so (with a window, once the window is open: opening it under llvmpipe can
    // take a while on a loaded machine, and notes played before are handled only after).
    const std::string ready = window ? "window open" : "Ctrl-C stops";
    for (int i = 0; i < 2000 && live->stderr_text().find(ready) == std::string::npos; ++i)
      std::this_thread::sleep_for(10ms);
    if (live->stderr_text().find(ready) == std::string::npos)
      return ::testing::AssertionFailure()
             << "guitarist live never said '" << ready << "'; stderr: " << live->stderr_text();
    std::this_thread::sleep_for(200ms);  // let JACK settle the connections
    return ::testing::AssertionSuccess();
  }
  // SIGINT, then the exit status (-1 when it did not exit in time).
  int stop() {
    // Closed, not destroyed: RtMidi 5.0's ~MidiOutJack frees its ring buffer before it closes its
    // JACK client, so the client's process thread can read freed memory (a SIGSEGV in
    // jack_ringbuffer_peek, seen here). The process ends with the test; the server's end ends it.
    keyboard->closePort();
    (void)test::never_destroyed(keyboard.release());
    live->signal(SIGINT);
    int status = 0;
    if (!live->wait(10000ms, status)) return -1;
    return status;
  }
};

}  // namespace

TEST(LiveCommand, EveryNoteOfAMelodySoundsWithItsPitchAndTheFilesAreWhole) {
  LiveRun run;
  ASSERT_TRUE(run.start({"--record", run.scratch / "take.wav", "--report", run.scratch / "take.json"}));
  const std::vector<int> melody{60, 62, 64, 65, 67, 65, 64, 62, 60, 59, 57, 55};
  const auto sent = play(*run.keyboard, *run.rec, melody);
  std::this_thread::sleep_for(300ms);
  const std::size_t recorded = run.rec->frames();
  const int status = run.stop();
  const std::string err = run.live->stderr_text();
  ASSERT_NE(status, -1) << "guitarist live did not stop on SIGINT; stderr:\n" << err;
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << "status " << status << "; stderr:\n" << err;

  // Every note sounded, at its pitch, in the audio the JACK client recorded.
  for (const Played& p : sent) {
    double level = 0.0;
    const double midi = heard_midi(*run.rec, p.frame, &level);
    EXPECT_GT(level, 1e-3) << "note " << p.pitch << " is silent";
    EXPECT_NEAR(midi, p.pitch, 0.35) << "note " << p.pitch << " sounded as " << midi;
  }
  // Silence before the first note (nothing sounds that was not played).
  EXPECT_LT(test::rms(run.rec->samples(), 0, sent.front().frame), 1e-4);

  // The report: one entry per note, all hits, asked = sounded.
  const nlohmann::json report = read_json(run.scratch / "take.json");
  ASSERT_EQ(report["notes"].size(), melody.size()) << err;
  for (std::size_t i = 0; i < melody.size(); ++i) {
    const auto& n = report["notes"][i];
    EXPECT_EQ(n["pitch"], melody[i]);
    EXPECT_EQ(n["status"], "hit") << i;
    EXPECT_EQ(n["sounded_pitch"], melody[i]);
    EXPECT_LE(n["sounded_onset_s"].get<double>() - n["onset_s"].get<double>(), 1e-6);
  }
  EXPECT_EQ(report["summary"]["hit"], melody.size());
  EXPECT_DOUBLE_EQ(report["summary"]["f1"].get<double>(), 1.0);

  // The recording: a whole WAV as long as the performance, with the melody in it.
  const synth::AudioData take = synth::read_audio(run.scratch / "take.wav");
  EXPECT_EQ(take.channels, 1);
  EXPECT_DOUBLE_EQ(take.sample_rate, 48000.0);
  // (The JACK client counts frames from its own activation, before the stream started: only what
  // it heard once connected is the stream's.)
  EXPECT_GE(take.samples.size(), recorded - run.rec->connected_at() - static_cast<std::size_t>(0.5 * 48000));
  // Each note is in the file at its sounded time on the stream clock, at its pitch.
  for (std::size_t i = 0; i < melody.size(); ++i) {
    const double at = report["notes"][i]["sounded_onset_s"].get<double>() + 0.025;
    const std::size_t from = static_cast<std::size_t>(at * 48000);
    const double hz = test::yin_hz(take.samples, from, static_cast<std::size_t>(0.085 * 48000), 48000);
    EXPECT_NEAR(hz > 0 ? test::hz_to_midi(hz) : 0.0, melody[i], 0.35) << "recorded note " << i;
  }
  for (const auto& e : fs::directory_iterator(run.scratch.dir))  // no temporaries left
    EXPECT_EQ(e.path().filename().string().find(".tmp"), std::string::npos) << e.path();
  EXPECT_NE(err.find("12 notes: 12 hit"), std::string::npos) << err;
  EXPECT_NE(err.find("0 dropped (queue full)"), std::string::npos) << err;
}

// With a display (the suite runs under xvfb-run), the window opens, draws the hands for the notes
// played (the performer on its own thread), and Ctrl-C ends it cleanly with the report written.
// The sound itself is checked by the tests without a window: a software-GL picture on a loaded
// machine starves a --no-realtime dummy JACK server, whose clock then says little about latency.
TEST(LiveCommand, WithADisplayTheWindowOpensAndCtrlCEndsItCleanly) {
#ifndef GTR_WITH_RENDER
  GTEST_SKIP() << "guitarist is built without the renderer (GTR_WITH_RENDER=OFF): no window to open";
#endif
  if (!std::getenv("DISPLAY")) GTEST_SKIP() << "no DISPLAY (run under xvfb-run -a)";
  LiveRun run;
  ASSERT_TRUE(run.start({"--report", run.scratch / "window.json"}, /*window=*/true));
  const std::vector<int> melody{60, 64, 67, 72};
  const auto sent = play(*run.keyboard, *run.rec, melody);
  const std::size_t played = sent.back().frame + static_cast<std::size_t>(0.5 * 48000);
  for (int i = 0; i < 1000 && run.rec->frames() < played; ++i) std::this_thread::sleep_for(10ms);
  const int status = run.stop();
  const std::string err = run.live->stderr_text();
  ASSERT_NE(status, -1) << "guitarist live did not stop on SIGINT; stderr:\n" << err;
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << "status " << status << "; stderr:\n" << err;
  EXPECT_NE(err.find("window open"), std::string::npos) << err;
  EXPECT_EQ(err.find("no window"), std::string::npos) << err;
  const nlohmann::json report = read_json(run.scratch / "window.json");
  EXPECT_GE(report["notes"].size(), 1u) << err;
  for (const auto& n : report["notes"]) EXPECT_NE(n["status"], "missed");
}

TEST(LiveCommand, AHandShiftPastMaxDelayIsHeardAsTheWrongNote) {
  LiveRun run;
  ASSERT_TRUE(run.start({"--report", run.scratch / "shift.json"}));
  // F4 in first position, then E5: fret 12 or higher on any string, far beyond a 50 ms shift.
  const auto sent = play(*run.keyboard, *run.rec, {65, 76}, 400ms);
  std::this_thread::sleep_for(300ms);
  const int status = run.stop();
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << run.live->stderr_text();
  const nlohmann::json report = read_json(run.scratch / "shift.json");
  ASSERT_EQ(report["notes"].size(), 2u);
  EXPECT_EQ(report["notes"][0]["status"], "hit");
  const auto& shifted = report["notes"][1];
  EXPECT_EQ(shifted["status"], "wrong");
  EXPECT_EQ(shifted["cause"], "too fast");
  const int wrong = shifted["sounded_pitch"].get<int>();
  EXPECT_NE(wrong, 76);
  EXPECT_NEAR(shifted["sounded_onset_s"].get<double>() - shifted["onset_s"].get<double>(), 0.050, 1e-6);
  // And that wrong pitch is what the JACK client heard, no later than max-delay plus a buffer.
  double level = 0.0;
  EXPECT_NEAR(heard_midi(*run.rec, sent[1].frame + static_cast<std::size_t>(0.050 * 48000), &level, false), wrong, 0.35)
      << "level " << level;
  // Until the deadline the string is quiet (the first note was released and damped), then loud.
  ASSERT_TRUE(run.rec->wait_for(sent[1].frame + 6000)) << "the JACK clock stood still";
  const double gap = test::rms(run.rec->samples(), sent[1].frame + 720, 1200);     // +15..+40 ms
  const double after = test::rms(run.rec->samples(), sent[1].frame + 3600, 2400);  // +75..+125 ms
  EXPECT_LT(gap, 0.1 * after) << "gap " << gap << ", after " << after;
}

TEST(LiveCommand, ARealPieceAtItsWrittenTempoIsPlayedAsTheSimulatedClockPlaysIt) {
  // The first 20 s of a ClassTab piece (its own sequenced MIDI, 169 notes with chords), played
  // into the command's MIDI port at the file's tempo, paced on JACK's clock. Its chords' keys come
  // at one instant and are voiced together only if the loop groups what arrives in one burst (the
  // simulated clock: 169 hits; each key on arrival: 165).
  const std::string file = std::string(GTR_SHARED_CLASSTAB_MIDI) + "/hvlchoro.mid";
  if (!fs::exists(file)) GTEST_SKIP() << file << " is absent (the shared data set): no real piece to play";
  const Score score = midi::read_smf_file(file);
  struct Msg {
    double t;
    int order;  // offs first at equal times
    unsigned char status, key, vel;
  };
  std::vector<Msg> msgs;
  for (const Note& n : score.notes)
    if (n.onset_s < 20.0) {
      msgs.push_back({n.onset_s, 1, 0x90, static_cast<unsigned char>(n.pitch),
                      static_cast<unsigned char>(std::clamp(n.velocity, 1, 127))});
      msgs.push_back({n.onset_s + n.duration_s, 0, 0x80, static_cast<unsigned char>(n.pitch), 0});
    }
  std::stable_sort(msgs.begin(), msgs.end(),
                   [](const Msg& a, const Msg& b) { return a.t != b.t ? a.t < b.t : a.order < b.order; });
  // What the simulated clock makes of the same messages (the command's defaults).
  const Fretboard board;
  perform::LivePerformer sim(board, fingering::HandrixOptions::preset(fingering::Skill::kIntermediate), {}, true,
                             false);
  perform::LivePerformer::Step step;
  for (const Msg& m : msgs) sim.on_message(m.status, m.key, m.vel, m.t, step);
  const std::size_t notes = sim.ledger().counts().notes, sim_hits = sim.ledger().counts().hits;
  ASSERT_GT(notes, 80u);

  LiveRun run;
  ASSERT_TRUE(run.start({"--report", run.scratch / "piece.json", "--record", run.scratch / "piece.wav"}));
  const std::size_t start = run.rec->frames() + 4800;
  std::vector<std::size_t> on_frames;
  for (const Msg& m : msgs) {
    const std::size_t at = start + static_cast<std::size_t>(m.t * run.rec->rate());
    while (run.rec->frames() < at) std::this_thread::sleep_for(200us);
    std::vector<unsigned char> bytes{m.status, m.key, m.vel};
    run.keyboard->sendMessage(&bytes);
    if (m.status == 0x90) on_frames.push_back(at);
  }
  ASSERT_TRUE(run.rec->wait_for(run.rec->frames() + 24000)) << "the JACK clock stood still";
  const int status = run.stop();
  const std::string err = run.live->stderr_text();
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << "status " << status << "; stderr:\n" << err;
  const nlohmann::json report = read_json(run.scratch / "piece.json");
  ASSERT_EQ(report["notes"].size(), notes) << err;
  std::size_t hits = 0;
  for (const auto& n : report["notes"]) {
    if (n["status"] == "hit") {
      ++hits;
      // Sounded within the max delay and a period of its key (the stream's clock).
      EXPECT_LE(n["sounded_onset_s"].get<double>() - n["onset_s"].get<double>(), 0.050 + 64.0 / 48000 + 1e-6);
    } else {
      EXPECT_FALSE(n["cause"].is_null()) << "a miss with no reason";  // every miss names why
    }
  }
  // The keys arrive on JACK's cycles (64 frames), not at the file's exact times: the same figure
  // as the simulated clock within a note or two.
  EXPECT_GE(hits + 2, sim_hits) << "simulated " << sim_hits << " of " << notes << ", live " << hits << "; stderr:\n"
                                << err;
  EXPECT_GE(static_cast<double>(hits), 0.98 * static_cast<double>(notes));
  // And the guitar was heard: the recording is loud where the notes were played.
  std::size_t heard = 0;
  for (std::size_t f : on_frames) heard += test::rms(run.rec->samples(), f, 4800) > 1e-3;
  EXPECT_GE(heard, on_frames.size() - 2);
}

TEST(LiveCommand, KillingTheJackServerEndsItWithAClearMessageAndKeepsTheRecording) {
  LiveRun run;
  ASSERT_TRUE(run.start({"--record", run.scratch / "cut.wav"}));
  // Three notes in first position (no hand shift: each sounds its own pitch at once).
  const auto sent = play(*run.keyboard, *run.rec, {60, 64, 67});
  // On a loaded machine a --no-realtime dummy server's frame clock runs behind the wall clock: wait
  // on JACK's own clock (the recorder's frames) until the last note has sounded, not on ours.
  const std::size_t last_heard = sent.back().frame + static_cast<std::size_t>(0.2 * 48000);
  for (int i = 0; i < 500 && run.rec->frames() < last_heard; ++i) std::this_thread::sleep_for(10ms);
  ASSERT_GE(run.rec->frames(), last_heard) << "the JACK clock stood still";
  // The last note's pitch, 25..110 ms into it (from its onset: this test is about the recording,
  // not latency).
  auto pitch_at = [](const std::vector<float>& x, std::size_t sent_at) {
    const std::size_t onset = note_onset(x, sent_at, x.size());
    const double hz = test::yin_hz(x, onset + static_cast<std::size_t>(0.025 * 48000),
                                   static_cast<std::size_t>(0.085 * 48000), 48000);
    return hz > 0 ? test::hz_to_midi(hz) : 0.0;
  };
  EXPECT_NEAR(pitch_at(run.rec->samples(), sent.back().frame), 67, 0.35)
      << "level " << test::rms(run.rec->samples(), sent.back().frame, static_cast<std::size_t>(0.2 * 48000));
  run.keyboard.reset();
  run.jack.stop();
  // What the JACK client heard of the stream: from the moment it was connected (it counts frames
  // from its own activation, which comes before guitarist's stream starts) to the server's end.
  const std::size_t connected = run.rec->connected_at(), recorded = run.rec->frames();
  const std::vector<float> heard(run.rec->samples().begin(),
                                 run.rec->samples().begin() + static_cast<std::ptrdiff_t>(recorded));
  run.rec.reset();
  int status = 0;
  ASSERT_TRUE(run.live->wait(15000ms, status)) << "guitarist live kept running without its JACK server";
  const std::string err = run.live->stderr_text();
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 1) << status << "\n" << err;
  EXPECT_NE(err.find("the JACK server is gone"), std::string::npos) << err;
  EXPECT_NE(err.find("recording so far is kept"), std::string::npos) << err;
  // guitarist's own notice, not RtAudio's: its handler cancels the thread printing its notice (seen:
  // std::cerr left failed, every message above lost; or the program terminated).
  EXPECT_EQ(err.find("RtApiJack: the Jack server is shutting down"), std::string::npos) << err;

  // The file holds everything the stream played until the server died. Line it up with what the
  // JACK client heard on the first note's first loud sample (the file is the stream's own samples:
  // the same synth fed the same events), then the file must reach the last frame the client heard,
  // less one period for the alignment (an event that raced the callback sounds a block later in
  // the stream than in the file) and one for the cycle the server died in. (Comparing frame counts
  // alone is wrong: the JACK client counts from its own activation, before guitarist's stream
  // started, so it "heard" more frames than the stream ever played.)
  const synth::AudioData cut = synth::read_audio(run.scratch / "cut.wav");
  auto first_loud = [](const std::vector<float>& x, std::size_t from) {
    for (std::size_t i = from; i < x.size(); ++i)
      if (std::abs(x[i]) > 0.01f) return i;
    return x.size();
  };
  const std::size_t in_heard = first_loud(heard, connected), in_file = first_loud(cut.samples, 0);
  ASSERT_LT(in_heard, heard.size()) << "the JACK client heard nothing";
  ASSERT_LT(in_file, cut.samples.size()) << "the recording is silent";
  const std::size_t file_of_heard_end = in_file + (recorded - in_heard);  // the file's frame of `recorded`
  EXPECT_GE(cut.samples.size() + 2 * 64, file_of_heard_end)
      << "the recording stops " << (file_of_heard_end - cut.samples.size()) << " frames before the stream did";
  // And the last note is in the file, at its pitch.
  const std::size_t last_in_file = in_file + (sent.back().frame - in_heard);
  EXPECT_NEAR(pitch_at(cut.samples, last_in_file > 960 ? last_in_file - 960 : 0), 67, 0.35)
      << "level " << test::rms(cut.samples, last_in_file, static_cast<std::size_t>(0.2 * 48000));
}

// A note that needs the hand to move sounds when the finger arrives, but never later than
// --max-delay after its note-on; past it, what the hand frets then sounds. Measured sample-
// accurately by one JACK client (note-on written at a known frame of a cycle, first loud sample
// on the same clock), over leaps up and down the neck, at the default 50 ms and at 20 ms: every
// note is heard no later than max-delay plus one period (the stream hears a note-on at the next
// cycle at the earliest), and the leaps really were delayed (so the bound is not met trivially).
TEST(LiveCommand, NoNoteSoundsLaterThanMaxDelayPlusOnePeriod) {
  test::JackServer jack{64};
  ASSERT_TRUE(jack.ok()) << "jackd -d dummy did not start (Debian: jackd2)";
  Scratch scratch;
  const std::vector<int> melody{65, 67, 69, 71, 72, 74, 76, 64, 77, 60, 81, 62, 70, 58, 79, 66, 73, 68, 63, 75};
  for (const int max_delay_ms : {50, 20}) {
    SCOPED_TRACE("--max-delay " + std::to_string(max_delay_ms));
    const std::string report_path = scratch / ("delay" + std::to_string(max_delay_ms) + ".json");
    test::Child live({test::guitarist_binary(), "live", "--midi-api", "jack", "--audio-api", "jack", "--no-window",
                      "--max-delay", std::to_string(max_delay_ms), "--report", report_path},
                     scratch / "stderr.txt");
    ASSERT_TRUE(live.started());
    for (int i = 0; i < 2000 && live.stderr_text().find("Ctrl-C stops") == std::string::npos; ++i)
      std::this_thread::sleep_for(10ms);
    test::JackProbe probe;
    ASSERT_TRUE(probe.ok());
    ASSERT_TRUE(probe.connect("guitarist-01:midi_in", "guitarist:out_left")) << live.stderr_text();
    std::this_thread::sleep_for(200ms);
    const long bound = std::lround(max_delay_ms * 1e-3 * probe.rate()) + static_cast<long>(probe.period());
    for (std::size_t i = 0; i < melody.size(); ++i) {
      ASSERT_TRUE(probe.wait_quiet(0.001f, 2400)) << "no silence before note " << i;
      const unsigned char key = static_cast<unsigned char>(melody[i]);
      const long on = probe.send(0x90, key, 100, static_cast<unsigned>(i * 23));
      ASSERT_GE(on, 0) << "the probe's note-on did not go out";
      const long heard = probe.first_loud(static_cast<std::size_t>(on), 0.01f);
      if (heard < 0) {
        live.signal(SIGINT);
        int st = 0;
        live.wait(10000ms, st);
        std::ifstream r(report_path);
        std::stringstream ss;
        ss << r.rdbuf();
        FAIL() << "note " << i << " (" << melody[i] << ") never sounded; report " << ss.str() << "\n"
               << live.stderr_text();
      }
      EXPECT_LE(heard - on, bound) << "note " << i << " (" << melody[i] << ") sounded "
                                   << 1000.0 * double(heard - on) / probe.rate() << " ms after its note-on";
      std::this_thread::sleep_for(150ms);
      probe.send(0x80, key, 0);
    }
    live.signal(SIGINT);
    int status = 0;
    ASSERT_TRUE(live.wait(10000ms, status)) << live.stderr_text();
    ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << live.stderr_text();
    // The report agrees: no pluck later than max-delay on the stream clock; some leaps were
    // delayed (the hand moved), some past the max delay sounded what the hand fretted then.
    const nlohmann::json report = read_json(report_path);
    ASSERT_EQ(report["notes"].size(), melody.size());
    std::size_t delayed = 0, wrong = 0;
    for (std::size_t i = 0; i < melody.size(); ++i) {
      const auto& n = report["notes"][i];
      const double d = n["sounded_onset_s"].get<double>() - n["onset_s"].get<double>();
      EXPECT_LE(d, max_delay_ms * 1e-3 + 1e-9) << i;
      delayed += d > 0.005;
      wrong += n["status"] == "wrong";
    }
    EXPECT_GE(delayed, 3u);
    EXPECT_GE(wrong, 1u);
  }
}
