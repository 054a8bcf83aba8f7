// memory_bench: does `guitarist`'s peak memory stay flat in the piece's length? Runs the commands as
// child processes on generated pieces and prints each one's peak RSS (ru_maxrss), in one run:
//
//   - the six-string arpeggio study of piece_render_bench (one note every 0.2 s) at 5 and at 40
//     minutes: `render -o out.wav` and `pose --bvh out.bvh`; the 40-minute peak over the 5-minute
//     one (issue 19's target: <= 1.25x);
//   - the same two pieces' video, `render -o out.mp4` (`--commands video`; needs a display, e.g.
//     under xvfb-run): a small picture at one frame a second, so the frames are cheap and what
//     grows, if anything, is the hands kept for them;
//   - scale_bench's chord piece with a million notes (about 4.3 hours): `render -o out.wav --rate
//     8000` (target: < 300 MB); the sample rate only sizes the synth's buffers and the WAV. Its
//     rehearsal costs ~6.5 ms a note (~1.5 h of CPU); `--million-piece arpeggio` renders the
//     arpeggio study of as many notes instead (~0.75 ms a note, 0.2 s apart: ~55 hours of music).
//
// --peer PATH runs the same with another build's guitarist (e.g. main's) for a before/after in the
// same run. The outputs are deleted as soon as they are measured.
//
//   memory_bench [--million N (0: skip)] [--million-piece chords|arpeggio] [--commands render,pose,video] [--peer PATH]
//                [--guitarist PATH] [--dir DIR]
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "bench_pieces.h"
#include "gtr/midi/smf_writer.h"

namespace fs = std::filesystem;
using namespace gtr;

namespace {

void write_midi(const Score& s, const fs::path& path) {
  const auto bytes = midi::write_smf(s);
  std::ofstream f(path, std::ios::binary);
  f.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
}

struct Measured {
  double mb = 0.0, cpu_s = 0.0;
  bool ok = false;
};

// `command` on `midi` with `bin`: render (a WAV at `rate`), pose (a BVH) or video (an MP4 of 96x54
// at 1 fps).
Measured measure(const std::string& bin, const std::string& command, const fs::path& midi, const std::string& rate,
                 const fs::path& dir) {
  const fs::path out = dir / (command == "pose" ? "out.bvh" : command == "video" ? "out.mp4" : "out.wav");
  std::vector<std::string> args{bin, command == "video" ? "render" : command, midi.string()};
  if (command == "pose") {
    args.insert(args.end(), {"--bvh", out.string()});
  } else if (command == "video") {
    args.insert(args.end(), {"-o", out.string(), "--resolution", "96x54", "--fps", "1"});
  } else {
    args.insert(args.end(), {"-o", out.string(), "--rate", rate});
  }
  const bench::Run r = bench::run_child(args, (dir / (command + ".log")).string());
  std::error_code ec;
  fs::remove(out, ec);
  Measured m;
  m.mb = static_cast<double>(r.peak_rss_kb) / 1024.0;
  m.cpu_s = r.cpu_s;
  m.ok = r.status == 0;
  if (!m.ok)
    std::fprintf(stderr, "memory_bench: %s %s failed (status %d), see %s\n", bin.c_str(), command.c_str(), r.status,
                 (dir / (command + ".log")).string().c_str());
  return m;
}

std::vector<std::string> split(const std::string& text) {
  std::vector<std::string> v;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) v.push_back(item);
  return v;
}

}  // namespace

int main(int argc, char** argv) {
  long million = 1000000;
  std::string million_piece = "chords";
  std::vector<std::string> commands{"render", "pose"};
  std::string bin = GTR_GUITARIST, peer,
              dir = (fs::temp_directory_path() / ("gtr-memory-" + std::to_string(getpid()))).string();
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&] { return i + 1 < argc ? std::string(argv[++i]) : std::string(); };
    if (a == "--million")
      million = std::atol(next().c_str());
    else if (a == "--million-piece" && i + 1 < argc &&
             (std::string(argv[i + 1]) == "chords" || std::string(argv[i + 1]) == "arpeggio"))
      million_piece = next();
    else if (a == "--commands")
      commands = split(next());
    else if (a == "--peer")
      peer = next();
    else if (a == "--guitarist")
      bin = next();
    else if (a == "--dir")
      dir = next();
    else {
      std::fprintf(
          stderr,
          "usage: %s [--million N] [--million-piece chords|arpeggio] [--commands render,pose,video] [--peer PATH] "
          "[--guitarist PATH] [--dir DIR]\n",
          argv[0]);
      return 2;
    }
  }
  fs::create_directories(dir);
  const fs::path p5 = fs::path(dir) / "arpeggio_5min.mid", p40 = fs::path(dir) / "arpeggio_40min.mid",
                 pm = fs::path(dir) / (million_piece + "_million.mid");
  const double bar_s = bench::kStepS * static_cast<double>(bench::kPattern.size());
  // The arpeggio study of whole bars holding at least `million` notes.
  const double million_minutes =
      std::ceil(static_cast<double>(million) / static_cast<double>(bench::kPattern.size())) * bar_s / 60.0;
  // The pieces are made in a child of their own: a child's peak RSS counts what it held before its
  // exec (a copy of this process), so this one stays small.
  std::fflush(stdout);
  if (const pid_t maker = fork(); maker == 0) {
    write_midi(bench::arpeggio_study(5.0), p5);
    write_midi(bench::arpeggio_study(40.0), p40);
    if (million > 0)
      write_midi(million_piece == "chords" ? bench::chord_piece(million) : bench::arpeggio_study(million_minutes), pm);
    std::_Exit(0);
  } else {
    int st = 0;
    if (maker < 0 || waitpid(maker, &st, 0) != maker || !WIFEXITED(st) || WEXITSTATUS(st) != 0)
      return std::fprintf(stderr, "memory_bench: could not write the pieces\n"), 1;
  }
  auto arpeggio_notes = [&](double minutes) {  // whole bars of bench::arpeggio_study
    return static_cast<std::size_t>(std::ceil(minutes * 60.0 / bar_s)) * bench::kPattern.size();
  };
  std::printf("pieces: arpeggio study 5 min (%zu notes), 40 min (%zu notes)", arpeggio_notes(5.0),
              arpeggio_notes(40.0));
  if (million > 0 && million_piece == "chords") std::printf(", chord piece %ld notes", million);
  if (million > 0 && million_piece == "arpeggio")
    std::printf(", arpeggio study %.0f min (%zu notes)", million_minutes, arpeggio_notes(million_minutes));
  std::printf("\n\n%-8s %-7s %10s %10s %9s %10s %9s\n", "binary", "command", "5 min MB", "40 min MB", "40/5", "1M MB",
              "1M cpu s");
  int failures = 0;
  std::vector<std::pair<std::string, std::string>> bins{{"this", bin}};
  if (!peer.empty()) bins.push_back({"peer", peer});
  for (const std::string& command : commands) {
    if (command != "render" && command != "pose" && command != "video") {
      std::fprintf(stderr, "memory_bench: --commands takes render, pose and video\n");
      return 2;
    }
    for (const auto& [name, path] : bins) {
      const Measured m5 = measure(path, command, p5, "48000", dir), m40 = measure(path, command, p40, "48000", dir);
      const double ratio = m40.mb / m5.mb;
      std::printf("%-8s %-7s %10.1f %10.1f %8.2fx", name.c_str(), command.c_str(), m5.mb, m40.mb, ratio);
      failures += !m5.ok + !m40.ok;
      if (million > 0 && command == "render") {
        const Measured mm = measure(path, command, pm, "8000", dir);
        std::printf(" %10.1f %9.1f", mm.mb, mm.cpu_s);
        failures += !mm.ok;
      }
      std::printf("\n");
      std::fflush(stdout);
    }
  }
  std::printf("\ntargets (issue 19): 40 min <= 1.25x the 5-minute peak; a million notes < 300 MB\n");
  fs::remove_all(dir);
  return failures ? 1 : 0;
}
