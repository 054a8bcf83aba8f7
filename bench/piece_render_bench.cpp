// A 10-minute six-string piece through the real `guitarist render PIECE.mid -o out.wav`, end to end
// (reading the MIDI file, fingering, the hands' motion, the contact check, the synth, the WAV),
// against STK's plain stk::Plucked playing exactly the same notes, in one run.
//
//   1. The piece: a six-string arpeggio (p on the bass, i m a above, every string every bar) over a
//      16-bar progression of open and barre chords, looped to 10 minutes; each note rings to the end
//      of its bar (`--piece romance`: the built-in piece, looped). Written as a MIDI file with
//      midi::write_smf.
//   2. `guitarist render` runs as a child process, --runs times: CPU time (user + sys, from wait4)
//      and wall time; medians are reported.
//   3. The notes the render played are the perform stage's SoundEvents. This program computes them
//      with the same stages and defaults the command uses, and proves they are the same by
//      rendering them itself and comparing the WAV byte for byte with the command's output.
//   4. STK: one Plucked per string (a guitar has six), noteOn at every pluck (and mute), noteOff at
//      every damp, at the same frames; the samples go to a buffer and then to a WAV file through
//      libsndfile (the same writer ours uses), --runs times in this process: CPU and wall medians.
//   5. Where our time goes: each stage timed in this process (CPU), medians over the runs (the hands:
//      perform::perform_streamed, as render runs them).
//
// Run: build-dir/bench/piece_render_bench [--runs N] [--minutes M] [--piece arpeggio|romance] [--keep DIR]
#include <Plucked.h>
#include <Stk.h>
#include <fcntl.h>
#include <spawn.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "bench_pieces.h"
#include "gtr/core/builtin_piece.h"
#include "gtr/core/guitar.h"
#include "gtr/core/score.h"
#include "gtr/fingering/evaluate.h"
#include "gtr/fingering/handrix.h"
#include "gtr/ik/motion.h"
#include "gtr/midi/smf_reader.h"
#include "gtr/midi/smf_writer.h"
#include "gtr/perform/performance.h"
#include "gtr/perform/stream.h"
#include "gtr/synth/guitar_synth.h"
#include "gtr/synth/wav_file.h"

extern char** environ;

using namespace gtr;

namespace {

constexpr double kRate = 48000.0;    // guitarist render's default
constexpr int kRehearsalRounds = 6;  // and its rehearsal (app::kDefaultRehearsalRounds)

// ---- the piece ----------------------------------------------------------------------------------

// ---- timing helpers -----------------------------------------------------------------------------

double cpu_now_s() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}
double wall_now_s() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}
double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}
double tv_s(const timeval& t) { return static_cast<double>(t.tv_sec) + 1e-6 * static_cast<double>(t.tv_usec); }

struct Times {
  std::vector<double> cpu_s, wall_s;
};

// Runs argv as a child (stdout and stderr to `log`), returns its CPU (user + sys) and wall time.
void run_child(const std::vector<std::string>& args, const std::string& log, Times& times) {
  std::vector<char*> argv;
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&actions, 1, 2);
  const double w0 = wall_now_s();
  pid_t pid = 0;
  const int err = posix_spawn(&pid, argv[0], &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (err != 0) throw std::runtime_error("cannot start " + args[0] + ": " + std::strerror(err));
  int status = 0;
  rusage ru{};
  if (wait4(pid, &status, 0, &ru) != pid) throw std::runtime_error("wait4 failed");
  const double w1 = wall_now_s();
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0)
    throw std::runtime_error(args[0] + " failed (status " + std::to_string(status) + "), see " + log);
  times.cpu_s.push_back(tv_s(ru.ru_utime) + tv_s(ru.ru_stime));
  times.wall_s.push_back(w1 - w0);
}

std::vector<char> file_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// ---- our stages, in process, with `guitarist render`'s defaults ----------------------------------

enum Stage { kRead, kFit, kPlan, kHands, kSynth, kWav, kStageCount };
constexpr const char* kStageNames[kStageCount] = {"read MIDI (midi)",
                                                  "fit to range (core)",
                                                  "fingering window W (fingering)",
                                                  "hands by window: motion, contact, rehearsal (ik, perform)",
                                                  "synth render_offline (synth)",
                                                  "WAV write (synth)"};

struct OurRun {
  std::vector<SoundEvent> events;
  std::size_t notes = 0;
  std::array<double, kStageCount> cpu_s{};
};

OurRun run_ours_in_process(const std::string& midi_path, const std::string& wav_path) {
  OurRun r;
  double t = cpu_now_s();
  auto lap = [&](Stage s) {
    const double now = cpu_now_s();
    r.cpu_s[s] = now - t;
    t = now;
  };
  const Fretboard board{GuitarSpec::classical()};
  Score score = midi::read_smf_file(midi_path);
  lap(kRead);
  fit_to_range(score, board, OutOfRange::kTranspose, midi_path);
  lap(kFit);
  const fingering::HandrixOptions options = fingering::HandrixOptions::preset(fingering::parse_skill("intermediate"));
  fingering::Plan plan = fingering::plan_with(fingering::Method::kWindow, score, board, options);
  lap(kPlan);
  // As render does: the stream run as fast as it goes, with the default rehearsal.
  perform::Performance performance =
      perform::perform_streamed(score, board, std::move(plan), options, kRehearsalRounds).performance;
  lap(kHands);
  synth::SynthConfig config;  // as app::make_synth_config with the defaults
  config.sample_rate = kRate;
  for (int s = 1; s <= kStrings; ++s) config.tuning.open_pitch[static_cast<std::size_t>(s - 1)] = board.open_pitch(s);
  config.scale_length_mm = board.spec().scale_length_mm;
  const auto samples = synth::render_offline(performance.events, config);
  lap(kSynth);
  synth::write_wav(wav_path, samples, kRate);
  lap(kWav);
  r.events = std::move(performance.events);
  r.notes = score.notes.size();
  return r;
}

// ---- STK ----------------------------------------------------------------------------------------

double midi_hz(int pitch) { return 440.0 * std::pow(2.0, (pitch - 69) / 12.0); }

// Six Plucked strings, the events at the frames our synth applies them (llround(time * rate)),
// the same number of frames as our WAV, then the WAV through libsndfile.
void run_stk(const std::vector<SoundEvent>& events, std::size_t frames, const std::string& wav_path) {
  stk::Stk::setSampleRate(kRate);
  std::vector<std::unique_ptr<stk::Plucked>> strings;
  for (int s = 0; s < kStrings; ++s) strings.push_back(std::make_unique<stk::Plucked>(40.0));
  std::vector<float> out(frames);
  std::size_t next = 0;
  for (std::size_t i = 0; i < frames; ++i) {
    while (next < events.size() &&
           static_cast<std::size_t>(std::llround(std::max(0.0, events[next].time_s) * kRate)) <= i) {
      const SoundEvent& e = events[next++];
      stk::Plucked& p = *strings[static_cast<std::size_t>(e.string - 1)];
      if (e.kind == SoundKind::kDamp)
        p.noteOff(0.5);
      else
        p.noteOn(midi_hz(e.pitch), e.velocity);
    }
    double sum = 0.0;
    for (auto& p : strings) sum += p->tick();
    out[i] = static_cast<float>(0.15 * sum);
  }
  synth::write_wav(wav_path, out, kRate);
}

void print_times(const char* what, const Times& t) {
  std::printf("%-44s CPU median %7.3f s (min %.3f, max %.3f)   wall median %7.3f s\n", what, median(t.cpu_s),
              *std::min_element(t.cpu_s.begin(), t.cpu_s.end()), *std::max_element(t.cpu_s.begin(), t.cpu_s.end()),
              median(t.wall_s));
}

}  // namespace

int main(int argc, char** argv) {
  int runs = 5;
  double minutes = 10.0;
  std::string keep, piece_name = "arpeggio";
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--runs" && i + 1 < argc) {
      runs = std::max(1, std::atoi(argv[++i]));
    } else if (a == "--minutes" && i + 1 < argc) {
      minutes = std::atof(argv[++i]);
    } else if (a == "--piece" && i + 1 < argc &&
               (std::string(argv[i + 1]) == "arpeggio" || std::string(argv[i + 1]) == "romance")) {
      piece_name = argv[++i];
    } else if (a == "--keep" && i + 1 < argc) {
      keep = argv[++i];
    } else {
      std::fprintf(stderr, "usage: %s [--runs N] [--minutes M] [--piece arpeggio|romance] [--keep DIR]\n", argv[0]);
      return 2;
    }
  }
  try {
    namespace fs = std::filesystem;
    const fs::path dir =
        keep.empty() ? fs::temp_directory_path() / ("gtr_piece_bench_" + std::to_string(getpid())) : fs::path(keep);
    fs::create_directories(dir);
    const std::string midi = (dir / "piece.mid").string(), ours_wav = (dir / "ours.wav").string(),
                      check_wav = (dir / "check.wav").string(), stk_wav = (dir / "stk.wav").string(),
                      log = (dir / "guitarist.log").string();
    const Score piece = piece_name == "romance" ? bench::loop_romance(minutes) : bench::arpeggio_study(minutes);
    {
      const auto bytes = midi::write_smf(piece);
      std::ofstream out(midi, std::ios::binary);
      out.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
    }
    std::printf("piece: %s, %zu notes, %.1f s (%s)\n", piece.title.c_str(), piece.notes.size(), piece.length_s,
                midi.c_str());

    const std::string guitarist = GTR_GUITARIST;
    Times ours, stk, in_process;
    std::vector<std::array<double, kStageCount>> stages;
    OurRun ref;
    for (int r = 0; r < runs; ++r) {  // interleaved, so a busy moment of the machine hits both
      run_child({guitarist, "render", midi, "-o", ours_wav}, log, ours);
      const double c0 = cpu_now_s(), w0 = wall_now_s();
      OurRun o = run_ours_in_process(midi, check_wav);
      in_process.cpu_s.push_back(cpu_now_s() - c0);
      in_process.wall_s.push_back(wall_now_s() - w0);
      stages.push_back(o.cpu_s);
      if (r == 0) {
        ref = std::move(o);
        if (file_bytes(ours_wav) != file_bytes(check_wav))
          throw std::runtime_error(
              "the command's WAV differs from this program's render of the events: not the same notes");
      }
      const std::size_t frames = synth::read_audio(check_wav).samples.size();
      const double s0 = cpu_now_s(), sw0 = wall_now_s();
      run_stk(ref.events, frames, stk_wav);
      stk.cpu_s.push_back(cpu_now_s() - s0);
      stk.wall_s.push_back(wall_now_s() - sw0);
    }
    std::size_t plucks = 0, mutes = 0, damps = 0;
    for (const SoundEvent& e : ref.events)
      (e.kind == SoundKind::kPluck ? plucks : e.kind == SoundKind::kMute ? mutes : damps)++;
    const auto audio = synth::read_audio(ours_wav);
    std::printf(
        "sounded: %zu plucks, %zu mutes, %zu damps; %.1f s of audio at %.0f Hz; "
        "the command's WAV equals this program's render of these events byte for byte\n",
        plucks, mutes, damps, static_cast<double>(audio.samples.size()) / audio.sample_rate, audio.sample_rate);
    std::printf("%d runs each, interleaved\n", runs);
    print_times("guitarist render (child process, whole job)", ours);
    print_times("stk::Plucked x6, same events + WAV", stk);
    std::printf("ratio STK / guitarist render: CPU %.2fx, wall %.2fx (above 1: ours takes less time)\n",
                median(stk.cpu_s) / median(ours.cpu_s), median(stk.wall_s) / median(ours.wall_s));
    print_times("our stages in this process (sum)", in_process);
    std::printf("where our time goes (CPU medians, in process):\n");
    for (int s = 0; s < kStageCount; ++s) {
      std::vector<double> v;
      for (const auto& st : stages) v.push_back(st[static_cast<std::size_t>(s)]);
      std::printf("  %-34s %7.3f s\n", kStageNames[s], median(v));
    }
    if (keep.empty()) fs::remove_all(dir);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "piece_render_bench: %s\n", e.what());
    return 1;
  }
  return 0;
}
