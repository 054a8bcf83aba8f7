// scale_bench: `guitarist tab` and `guitarist render` (audio) on generated MIDI files from 1k to 1M
// notes, each run as a child process; prints wall time, CPU time (user + sys) and the child's peak
// memory (ru_maxrss) per size, and the growth exponent between sizes (1 = linear, 2 = quadratic).
//
//   scale_bench [--sizes 1000,10000,100000,1000000] [--render-max 1000000] [--rate 8000]
//               [--dir /tmp/gtr-scale] [--mode hands|ideal] [--keep] [--guitarist PATH]
//
// The piece: chords of 3 to 6 notes from common open and barre shapes, 8 a second (120 bpm
// sixteenths), so 1M notes is about 7 hours of music; render uses a low sample rate by default so
// that the largest WAV still fits on /tmp (the rate does not change what the curve shows). The files
// are generated under --dir at run time and deleted afterwards (never committed).
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "bench_pieces.h"
#include "gtr/core/score.h"
#include "gtr/midi/smf_writer.h"

namespace fs = std::filesystem;

namespace {

std::vector<long> parse_list(const std::string& text) {
  std::vector<long> v;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) v.push_back(std::stol(item));
  return v;
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<long> sizes{1000, 10000, 100000, 1000000};
  long render_max = 1000000;
  std::string rate = "8000", mode = "hands", dir = "/tmp/gtr-scale-" + std::to_string(getpid());
  bool keep = false;
  std::string bin = GTR_GUITARIST;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&] { return i + 1 < argc ? std::string(argv[++i]) : std::string(); };
    if (a == "--sizes")
      sizes = parse_list(next());
    else if (a == "--render-max")
      render_max = std::stol(next());
    else if (a == "--rate")
      rate = next();
    else if (a == "--dir")
      dir = next();
    else if (a == "--mode")
      mode = next();
    else if (a == "--keep")
      keep = true;
    else if (a == "--guitarist")
      bin = next();
    else {
      std::fprintf(stderr, "scale_bench: unknown argument %s\n", a.c_str());
      return 2;
    }
  }
  fs::create_directories(dir);
  std::printf("guitarist: %s\nrender: --rate %s --performance %s\n\n", bin.c_str(), rate.c_str(), mode.c_str());
  std::printf("%9s %10s %8s %9s %9s %9s %12s %7s\n", "notes", "MIDI MB", "command", "wall s", "cpu s", "peak MB",
              "cpu us/note", "growth");
  struct Prev {
    long n = 0;
    double cpu = 0;
  } prev_tab, prev_render;
  int failures = 0;
  for (long n : sizes) {
    const fs::path mid = fs::path(dir) / ("piece_" + std::to_string(n) + ".mid");
    {
      const auto bytes = gtr::midi::write_smf(gtr::bench::chord_piece(n));
      std::ofstream f(mid, std::ios::binary);
      f.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
    }
    const double mb = static_cast<double>(fs::file_size(mid)) / 1e6;
    auto report = [&](const char* what, const gtr::bench::Run& r, Prev& prev) {
      char growth[16] = "";
      if (prev.n && prev.cpu > 0 && r.cpu_s > 0)
        std::snprintf(growth, sizeof growth, "%.2f",
                      std::log(r.cpu_s / prev.cpu) / std::log(static_cast<double>(n) / static_cast<double>(prev.n)));
      std::printf("%9ld %10.2f %8s %9.2f %9.2f %9.1f %12.2f %7s%s\n", n, mb, what, r.wall_s, r.cpu_s,
                  static_cast<double>(r.peak_rss_kb) / 1024.0, 1e6 * r.cpu_s / static_cast<double>(n), growth,
                  r.status ? ("  FAILED (status " + std::to_string(r.status) + ")").c_str() : "");
      std::fflush(stdout);
      prev = {n, r.cpu_s};
      failures += r.status != 0;
    };
    const gtr::bench::Run tab =
        gtr::bench::run_child({bin, "tab", "--format", "csv", mid.string()}, (fs::path(dir) / "tab.log").string());
    report("tab", tab, prev_tab);
    if (n <= render_max) {
      const fs::path wav = fs::path(dir) / "out.wav";
      const gtr::bench::Run render = gtr::bench::run_child(
          {bin, "render", mid.string(), "-o", wav.string(), "--rate", rate, "--performance", mode},
          (fs::path(dir) / "render.log").string());
      report("render", render, prev_render);
      fs::remove(wav);
    }
    if (!keep) fs::remove(mid);
  }
  if (!keep) fs::remove_all(dir);
  return failures ? 1 : 0;
}
