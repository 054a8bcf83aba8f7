// The full sweep behind the compare tests: for every file x of ../shared/data/classtab-midi (or
// the folder given) three F1 figures,
//   render  compare(render(x), x): our synth playing the IDEAL performance (every note of the
//           lowest-fret plan sounds as written, the hands are not simulated), against the MIDI;
//           the fair input for judging the analysis (target 0.95);
//   r-vs-ev compare(render(x), what its events play): the same audio against the notes the plan
//           really sounds (a six-string plan drops what exceeds six strings at once);
//   ceil    no audio: what its events play scored against x as a note list (unisons merged as
//           compare merges them), the F1 a perfect analysis of render(x) would get against x;
//   fluid   compare(fluidsynth(x), x): FluidSynth's documented rendering against the MIDI (0.90);
//   r-vs-f  compare(render(x), fluidsynth(x)): audio against audio, two instruments (aim 0.85).
// With --hands, three more: our synth playing what the simulated hands really did (as `guitarist
// render` does by default),
//   hands   compare(hands(x), x): what a user sees; notes the hands missed are rightly errors;
//   perf    the performance's own F1 against the score (what the hands achieved);
//   h-vs-s  compare(hands(x), what the performance says sounded): the analysis alone (0.95).
// Prints one line per file, then min / median / mean and the count under target per column; exits
// 1 when a file is under the first two targets.
// Usage: compare_sweep [--only SUBSTRING] [--cache DIR] [--reports DIR] [--hands] [FOLDER]
//   --cache DIR    keep FluidSynth's renders there (reused when present)
//   --reports DIR  write the HTML report of every comparison under target there
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <string>
#include <vector>

#include "compare_common.h"
#include "gtr/compare/report.h"
#include "gtr/midi/smf_reader.h"

namespace {

struct Column {
  const char* name;
  double target;
  std::vector<double> f1;
  int under() const {
    return static_cast<int>(std::count_if(f1.begin(), f1.end(), [&](double v) { return v < target; }));
  }
  void summary() const {
    if (f1.empty()) {
      std::printf("%-8s (not run)\n", name);
      return;
    }
    std::vector<double> v = f1;
    std::sort(v.begin(), v.end());
    double sum = 0;
    for (double x : v) sum += x;
    const double median = v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
    std::printf("%-8s files %zu  min %.3f  median %.3f  mean %.3f  under %.2f: %d\n", name, v.size(), v.front(), median,
                sum / static_cast<double>(v.size()), target, under());
  }
};

void write_report(const std::string& dir, const std::string& name, const gtr::compare::Comparison& c,
                  const std::string& a, const std::string& r) {
  if (dir.empty()) return;
  std::filesystem::create_directories(dir);
  std::ofstream(std::filesystem::path(dir) / (name + ".html")) << gtr::compare::html_report(c, a, r);
}

// The F1 of the notes `played` against `score`, both as compare scores them (unisons merged).
double ceiling_f1(const gtr::Score& score, const gtr::Score& played) {
  const double window = gtr::compare::CompareOptions{}.unison_window_s;
  auto notes = [&](const gtr::Score& s) {
    std::vector<gtr::compare::TimedPitch> v;
    for (const gtr::Note& n : gtr::compare::merge_unisons(s, window).notes)
      v.push_back({n.onset_s, n.onset_s + n.duration_s, static_cast<double>(n.pitch)});
    return v;
  };
  const auto ref = notes(score), est = notes(played);
  return gtr::compare::make_scores(gtr::compare::match_notes(ref, est, {}).size(), ref.size(), est.size()).f1;
}

}  // namespace

int main(int argc, char** argv) {
  std::filesystem::path dir = GTR_SHARED_CLASSTAB_MIDI;
  std::string only, cache, reports;
  bool hands = false;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--only") && i + 1 < argc)
      only = argv[++i];
    else if (!std::strcmp(argv[i], "--cache") && i + 1 < argc)
      cache = argv[++i];
    else if (!std::strcmp(argv[i], "--reports") && i + 1 < argc)
      reports = argv[++i];
    else if (!std::strcmp(argv[i], "--hands"))
      hands = true;
    else
      dir = argv[i];
  }
  if (!std::filesystem::is_directory(dir)) {
    std::fprintf(stderr, "compare_sweep: %s: no such folder\n", dir.c_str());
    return 2;
  }
  std::vector<std::filesystem::path> files;
  for (const auto& e : std::filesystem::directory_iterator(dir))
    if (e.path().extension() == ".mid" && e.path().filename().string().find(only) != std::string::npos)
      files.push_back(e.path());
  std::sort(files.begin(), files.end());
  const bool fluid = std::system("command -v fluidsynth >/dev/null 2>&1") == 0 &&
                     std::filesystem::exists("/usr/share/sounds/sf2/FluidR3_GM.sf2");
  Column events{"r-vs-ev", 0.95, {}}, ceiling{"ceil", 0.0, {}};
  Column render{"render", 0.95, {}}, fluidc{"fluid", 0.90, {}}, cross{"r-vs-f", 0.85, {}};
  Column handsc{"hands", 0.0, {}}, perfc{"perf", 0.0, {}}, analysis{"h-vs-s", 0.95, {}};
  double audio_s = 0, compare_s = 0;
  std::printf("%-52s %7s %7s %7s %6s %7s %7s", "file", "render", "fluid", "r-vs-f", "notes", "r-vs-ev", "ceil");
  if (hands) std::printf(" %7s %7s %7s", "hands", "perf", "h-vs-s");
  std::printf("\n");
  for (const auto& file : files) {
    const std::string stem = file.stem().string();
    const gtr::Score score = gtr::midi::read_smf_file(file.string());
    gtr::Score played;
    const auto audio = gtr::bench::render_with_our_synth(score, &played);
    const auto t0 = std::chrono::steady_clock::now();
    const auto r = gtr::compare::compare_to_score(audio, score);
    compare_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    audio_s += audio.duration_s();
    render.f1.push_back(r.scores.f1);
    const auto rev = gtr::compare::compare_to_score(audio, played);
    const double f1_events = rev.scores.f1;
    events.f1.push_back(f1_events);
    if (r.scores.f1 < render.target)
      write_report(reports, stem + ".events", rev, "our render (ideal)", "what its events play");
    const double f1_ceiling = ceiling_f1(score, played);
    ceiling.f1.push_back(f1_ceiling);
    if (r.scores.f1 < render.target)
      write_report(reports, stem + ".render", r, "our render (ideal)", file.filename().string());
    double f1_fluid = -1, f1_cross = -1;
    gtr::compare::MonoAudio fa;
    if (fluid && gtr::bench::render_with_fluidsynth(file, fa, cache)) {
      const auto f = gtr::compare::compare_to_score(fa, score);
      f1_fluid = f.scores.f1;
      fluidc.f1.push_back(f1_fluid);
      if (f1_fluid < fluidc.target) write_report(reports, stem + ".fluid", f, "fluidsynth", file.filename().string());
      const auto x = gtr::compare::compare_to_audio(audio, fa);
      f1_cross = x.scores.f1;
      cross.f1.push_back(f1_cross);
      if (f1_cross < cross.target) write_report(reports, stem + ".cross", x, "our render (ideal)", "fluidsynth");
    }
    std::printf("%-52.52s %7.3f %7.3f %7.3f %6zu %7.3f %7.3f", file.filename().c_str(), r.scores.f1, f1_fluid, f1_cross,
                score.notes.size(), f1_events, f1_ceiling);
    if (hands) {
      gtr::Score sounded;
      double perf_f1 = 0.0;
      const auto ha = gtr::bench::render_with_hands(score, sounded, perf_f1);
      const auto h = gtr::compare::compare_to_score(ha, score);
      const auto hs = gtr::compare::compare_to_score(ha, sounded);
      handsc.f1.push_back(h.scores.f1);
      perfc.f1.push_back(perf_f1);
      analysis.f1.push_back(hs.scores.f1);
      if (hs.scores.f1 < analysis.target)
        write_report(reports, stem + ".hands", hs, "our render (hands)", "what sounded");
      std::printf(" %7.3f %7.3f %7.3f", h.scores.f1, perf_f1, hs.scores.f1);
    }
    std::printf("\n");
    std::fflush(stdout);
  }
  render.summary();
  events.summary();
  ceiling.summary();
  fluidc.summary();
  cross.summary();
  if (hands) handsc.summary(), perfc.summary(), analysis.summary();
  std::printf("compare_to_score: %.1f s of audio in %.1f s (%.0fx real time)\n", audio_s, compare_s,
              audio_s / std::max(compare_s, 1e-9));
  return render.under() + fluidc.under() ? 1 : 0;
}
