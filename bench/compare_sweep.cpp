// The full sweep behind the compare tests: for every file of ../shared/data/classtab-midi (or the
// folder given), F1 of compare(render(x), x) with our synth and of compare(fluidsynth(x), x).
// Prints one line per file and the mean and minimum; exits 1 when any file is under the targets
// (0.95 and 0.90). Usage: compare_sweep [FOLDER]
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <vector>

#include "compare_common.h"
#include "gtr/midi/smf_reader.h"

int main(int argc, char** argv) {
  const std::filesystem::path dir = argc > 1 ? argv[1] : GTR_SHARED_CLASSTAB_MIDI;
  if (!std::filesystem::is_directory(dir)) {
    std::fprintf(stderr, "compare_sweep: %s: no such folder\n", dir.c_str());
    return 2;
  }
  std::vector<std::filesystem::path> files;
  for (const auto& e : std::filesystem::directory_iterator(dir))
    if (e.path().extension() == ".mid") files.push_back(e.path());
  std::sort(files.begin(), files.end());
  const bool fluid = std::system("command -v fluidsynth >/dev/null 2>&1") == 0 &&
                     std::filesystem::exists("/usr/share/sounds/sf2/FluidR3_GM.sf2");
  double sum_r = 0, sum_f = 0, min_r = 1, min_f = 1, audio_s = 0, compare_s = 0;
  int below = 0;
  std::printf("%-58s %8s %8s %7s\n", "file", "render", "fluid", "notes");
  for (const auto& file : files) {
    const gtr::Score score = gtr::midi::read_smf_file(file.string());
    const auto audio = gtr::bench::render_with_our_synth(score);
    const auto t0 = std::chrono::steady_clock::now();
    const auto r = gtr::compare::compare_to_score(audio, score);
    compare_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    audio_s += audio.duration_s();
    double f1_fluid = -1;
    gtr::compare::MonoAudio fa;
    if (fluid && gtr::bench::render_with_fluidsynth(file, fa)) f1_fluid = gtr::compare::compare_to_score(fa, score).scores.f1;
    std::printf("%-58s %8.3f %8.3f %7zu\n", file.filename().c_str(), r.scores.f1, f1_fluid, score.notes.size());
    std::fflush(stdout);
    sum_r += r.scores.f1;
    min_r = std::min(min_r, r.scores.f1);
    if (f1_fluid >= 0) sum_f += f1_fluid, min_f = std::min(min_f, f1_fluid);
    if (r.scores.f1 < 0.95 || (f1_fluid >= 0 && f1_fluid < 0.90)) ++below;
  }
  const double n = static_cast<double>(std::max<std::size_t>(1, files.size()));
  std::printf("files %zu  render F1 mean %.3f min %.3f  fluidsynth F1 mean %.3f min %.3f  under target: %d\n", files.size(),
              sum_r / n, min_r, fluid ? sum_f / n : -1.0, fluid ? min_f : -1.0, below);
  std::printf("compare_to_score: %.1f s of audio in %.1f s (%.0fx real time)\n", audio_s, compare_s, audio_s / std::max(compare_s, 1e-9));
  return below ? 1 : 0;
}
