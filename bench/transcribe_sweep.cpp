// The learned transcriber (Basic Pitch, compare/basic_pitch.h) over every file x of
// ../shared/data/classtab-midi (or the folder given), scored with mir_eval's conventions (onset
// 50 ms, pitch 50 cents, offsets ignored; the score's unison doublings merged as compare merges
// them). Columns:
//   bp-fluid  Basic Pitch blind on FluidSynth's render of x (FluidR3 GM, reverb and chorus on)
//             against x: the figure to quote beside Basic Pitch's published GuitarSet note F1
//             (about 0.79, Bittner et al. 2022);
//   bp-steel  Basic Pitch blind on our synth's render of x (ideal performance, steel strings)
//             against what its events play;
//   r-vs-f    compare_to_audio_learned(our render, FluidSynth's): our render's own notes (what its
//             events play) against Basic Pitch's transcription of FluidSynth's, aligned by the
//             chroma path and both sides' onsets,
//             and our notes checked in its onset posteriorgram (target 0.90);
//   r-vs-f2   both sides' blind transcriptions matched (compare_note_lists; no knowledge of what
//             our render played, no check in the posteriorgram).
// Prints one line per file, then min / median / mean and the count under target per column, and
// the CPU seconds per second of audio of the transcriber.
// Usage: transcribe_sweep [--only SUBSTRING] [--files FIRST:END] [--cache DIR] [--reports DIR] [--tail S]
//                         [--cross-only] [FOLDER]
//   --files FIRST:END  only the files FIRST..END-1 of the sorted list (to split a run in parts)
//   --tail S           our render kept S seconds past its last event (default 1.5; the command keeps 2)
//   --cross-only       only the r-vs-f column (no blind transcription of our render: about half the time)
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <fstream>
#include <string>
#include <vector>

#include "compare_common.h"
#include "gtr/compare/basic_pitch.h"
#include "gtr/compare/report.h"
#include "gtr/midi/smf_reader.h"

namespace {

namespace cmp = gtr::compare;

struct Column {
  const char* name;
  double target;
  std::vector<double> f1;
  void summary() const {
    if (f1.empty()) return;
    std::vector<double> v = f1;
    std::sort(v.begin(), v.end());
    double sum = 0;
    for (double x : v) sum += x;
    const double median = v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
    const auto under = std::count_if(v.begin(), v.end(), [&](double x) { return x < target; });
    std::printf("%-9s files %zu  min %.3f  median %.3f  mean %.3f  under %.2f: %ld\n", name, v.size(), v.front(),
                median, sum / static_cast<double>(v.size()), target, static_cast<long>(under));
  }
};

std::vector<cmp::TimedPitch> notes_of(const gtr::Score& s) {
  std::vector<cmp::TimedPitch> v;
  for (const gtr::Note& n : cmp::merge_unisons(s, cmp::CompareOptions{}.unison_window_s).notes)
    v.push_back({n.onset_s, n.onset_s + n.duration_s, static_cast<double>(n.pitch)});
  return v;
}

std::vector<cmp::TimedPitch> timed(const std::vector<cmp::TranscribedNote>& found) {
  std::vector<cmp::TimedPitch> est;
  for (const auto& n : found) est.push_back({n.onset_s, n.offset_s, static_cast<double>(n.pitch)});
  return est;
}

double f1_of(const std::vector<cmp::TimedPitch>& est, const std::vector<cmp::TimedPitch>& ref) {
  return cmp::make_scores(cmp::match_notes(ref, est, {}).size(), ref.size(), est.size()).f1;
}

double cpu_s() { return static_cast<double>(std::clock()) / CLOCKS_PER_SEC; }

}  // namespace

int main(int argc, char** argv) {
  std::filesystem::path dir = GTR_SHARED_CLASSTAB_MIDI;
  std::string only, cache, reports;
  std::size_t first = 0, end = static_cast<std::size_t>(-1);
  double tail_s = 1.5;
  bool cross_only = false;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--only") && i + 1 < argc)
      only = argv[++i];
    else if (!std::strcmp(argv[i], "--files") && i + 1 < argc && std::sscanf(argv[i + 1], "%zu:%zu", &first, &end) == 2)
      ++i;
    else if (!std::strcmp(argv[i], "--cache") && i + 1 < argc)
      cache = argv[++i];
    else if (!std::strcmp(argv[i], "--reports") && i + 1 < argc)
      reports = argv[++i];
    else if (!std::strcmp(argv[i], "--tail") && i + 1 < argc)
      tail_s = std::atof(argv[++i]);
    else if (!std::strcmp(argv[i], "--cross-only"))
      cross_only = true;
    else
      dir = argv[i];
  }
  if (!std::filesystem::is_directory(dir)) {
    std::fprintf(stderr, "transcribe_sweep: %s: no such folder\n", dir.c_str());
    return 2;
  }
  const cmp::BasicPitch model;
  std::vector<std::filesystem::path> files;
  for (const auto& e : std::filesystem::directory_iterator(dir))
    if (e.path().extension() == ".mid" && e.path().filename().string().find(only) != std::string::npos)
      files.push_back(e.path());
  std::sort(files.begin(), files.end());
  files.erase(files.begin(), files.begin() + static_cast<long>(std::min(first, files.size())));
  if (end >= first && end - first < files.size()) files.resize(end - first);
  Column fluid{"bp-fluid", 0.0, {}}, steel{"bp-steel", 0.0, {}}, cross{"r-vs-f", 0.90, {}}, cross2{"r-vs-f2", 0.0, {}};
  double audio_s = 0.0, transcribe_cpu = 0.0;
  std::printf("%-52s %8s %8s %8s %8s %6s %7s %7s\n", "file", "bp-fluid", "bp-steel", "r-vs-f", "r-vs-f2", "notes",
              "ours_s", "fluid_s");
  for (const auto& file : files) {
    const gtr::Score score = gtr::midi::read_smf_file(file.string());
    gtr::Score played;
    const auto ours = gtr::bench::render_with_our_synth(score, &played, gtr::synth::StringSet::kSteel, tail_s);
    const auto played_notes = notes_of(played);
    double f_steel = -1, f_fluid = -1, f_cross = -1, f_cross2 = -1;
    std::vector<cmp::TimedPitch> ours_notes;
    if (!cross_only) {
      const double t0 = cpu_s();
      ours_notes = timed(cmp::transcribe_basic_pitch(ours, model));
      transcribe_cpu += cpu_s() - t0;
      f_steel = f1_of(ours_notes, played_notes);
      audio_s += ours.duration_s();
      steel.f1.push_back(f_steel);
    }
    cmp::MonoAudio fa;
    if (gtr::bench::render_with_fluidsynth(file, fa, cache, true)) {
      const double t0 = cpu_s();
      const auto fluid_post = model.posteriorgrams(cmp::resample(fa, cmp::kBasicPitchRate));
      std::vector<cmp::TimedPitch> fluid_notes;
      for (const auto& n : cmp::notes_from_posteriorgrams(fluid_post))
        fluid_notes.push_back(
            {cmp::model_frame_time(n.start_frame), cmp::model_frame_time(n.end_frame), static_cast<double>(n.pitch)});
      transcribe_cpu += cpu_s() - t0;
      f_fluid = f1_of(fluid_notes, notes_of(score));
      audio_s += fa.duration_s();
      fluid.f1.push_back(f_fluid);
      const auto x = cmp::compare_to_audio_learned(ours, fa, fluid_post, played_notes);
      f_cross = x.scores.f1;
      cross.f1.push_back(f_cross);
      if (!reports.empty() && f_cross < cross.target) {
        std::filesystem::create_directories(reports);
        std::ofstream(std::filesystem::path(reports) / (file.stem().string() + ".html"))
            << cmp::html_report(x, "our render (steel, its own notes)", "fluidsynth (Basic Pitch)");
      }
      if (!cross_only) {
        f_cross2 = cmp::compare_note_lists(ours, fa, ours_notes, fluid_notes).scores.f1;
        cross2.f1.push_back(f_cross2);
      }
    }
    std::printf("%-52.52s %8.3f %8.3f %8.3f %8.3f %6zu %7.2f %7.2f\n", file.filename().c_str(), f_fluid, f_steel,
                f_cross, f_cross2, score.notes.size(), ours.duration_s(), fa.duration_s());
    std::fflush(stdout);
  }
  fluid.summary();
  steel.summary();
  cross.summary();
  cross2.summary();
  std::printf("transcriber: %.1f s of audio in %.1f s of CPU (%.3f s per s)\n", audio_s, transcribe_cpu,
              transcribe_cpu / std::max(audio_s, 1e-9));
  return 0;
}
