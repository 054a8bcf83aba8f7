// ik_perform_sweep: how many notes the posed hands really hit, through the perform stage (a string
// sounds only when a plucking finger crosses it; its pitch is what the fretting hand does there).
// Runs the built-in piece and every .mid file of ../shared/data/classtab-midi (or the files/folder
// given) at their written tempo and prints hit % per file, the misses by cause, and a total.
//   ik_perform_sweep [--fingering window|global|lowest|live] [--misses] [--why] [--tempo F] [--param NAME=VALUE ...]
//                    [--rehearse N] [--stream [--seams]] [FILE.mid|FOLDER ...]
// `--rehearse N` (default 0 here, the optimiser's plan alone): up to N rounds of perform::rehearse,
// as `guitarist render` does by default.
// `--param` sets a fingering model parameter (gtr::fingering::set_parameter), for A/B runs.
// `--why` adds, per file, how many of the misses are notes the model cannot play as written
// (perform::cannot_play: a unison on one string, a string shared in the chord, or a chord the
// fingering itself found no playable way for: span too wide, more stopped notes than fingers, more
// notes than strings) and lists the plan's warnings; the rest are the motion's misses (the causes
// above). The total line always splits the notes so.
// `--seams` (with --stream) keeps the windows' motions and adds, per file and over all, the fastest
// joint turn where one window's hands take over from the last (ik::MotionSequence::seam_speed, at
// 240 fps through each lead-in) as a share of its speed limit, and the most a seam adds to what the
// windows' own motions do there (the motion alone can turn a finger joint past its limit at 240 fps
// on some pieces; the seam's share is what the lead-in bounds).
// `--builtin` runs only the built-in piece. Exit code 0 always (a figure, not a gate: the tests gate).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "gtr/core/builtin_piece.h"
#include "gtr/core/guitar.h"
#include "gtr/fingering/evaluate.h"
#include "gtr/fingering/handrix.h"
#include "gtr/fingering/planner.h"
#include "gtr/ik/motion.h"
#include "gtr/ik/motion_sequence.h"
#include "gtr/midi/smf_reader.h"
#include "gtr/perform/performance.h"
#include "gtr/perform/rehearse.h"
#include "gtr/perform/stream.h"

namespace {

struct Totals {
  std::size_t notes = 0, hits = 0;
  std::map<std::string, std::size_t> causes;
  std::map<std::string, std::size_t> fingering_flagged;  // misses the model cannot play as written, by reason
  std::size_t cannot_play = 0;
  std::size_t seams = 0;
  double seam_ratio = 0.0;  // --seams: the fastest joint across a seam, over its limit
  std::string seam_where;
  double seam_added = 0.0;  // --seams: the most a seam adds to a joint's own speed, over its limit
};
bool g_why = false;
int g_rehearse = 0;
bool g_stream =
    false;  // --stream: the performance a window at a time (perform::PerformanceStream), as play and render do
bool g_seams = false;  // --seams: and how fast the joints move across its seams

gtr::fingering::HandrixOptions g_options = gtr::fingering::HandrixOptions::preset(gtr::fingering::Skill::kIntermediate);

void run(const std::string& name, gtr::Score score, const std::string& method, double tempo, bool misses, Totals& all) {
  const gtr::Fretboard board;
  if (tempo != 1.0) gtr::scale_tempo(score, tempo);
  gtr::fit_to_range(score, board, gtr::OutOfRange::kTranspose, name);
  const auto t0 = std::chrono::steady_clock::now();
  // (A name of no planner, or of one that takes no rehearsal: rehearse refuses it.)
  gtr::fingering::Method m = gtr::fingering::Method::kNone;
  for (const gtr::fingering::Method k : gtr::fingering::kPlanners)
    if (method == gtr::fingering::to_string(k)) m = k;
  gtr::perform::StreamOptions stream;
  stream.keep_motion = g_seams;
  const gtr::perform::Rehearsal rehearsal =
      g_stream ? gtr::perform::perform_streamed(score, board, gtr::fingering::plan_with(m, score, board, g_options),
                                                g_options, g_rehearse, {}, {}, {}, stream)
               : gtr::perform::rehearse(score, board, m, g_options, g_rehearse);
  const gtr::fingering::Plan& plan = rehearsal.plan;
  const gtr::perform::Performance& perf = rehearsal.performance;
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::map<std::string, std::size_t> causes;
  std::map<std::string, std::size_t> by_fingering;
  std::size_t hits = 0;
  for (std::size_t i = 0; i < perf.notes.size(); ++i) {
    const auto& o = perf.notes[i];
    if (o.status == gtr::perform::NoteStatus::kHit) {
      ++hits;
      continue;
    }
    const std::string key = std::string(gtr::perform::to_string(o.status)) + ": " + gtr::perform::to_string(o.cause);
    ++causes[key];
    const char* why = i < plan.notes.size() ? gtr::perform::cannot_play(plan.notes[i], o) : nullptr;
    if (why) ++by_fingering[why];
    if (misses && i < plan.notes.size()) {
      const auto& f = plan.notes[i];
      std::printf("    %8.3f s  pitch %3d  s%d f%-2d finger %d hp %-2d pluck %c: %s, sounded %d, tip off %.1f mm\n",
                  score.notes[i].onset_s, score.notes[i].pitch, f.string, f.fret, f.finger, f.hand_position,
                  static_cast<char>(f.pluck), key.c_str(), o.sounded_pitch.value_or(-1), o.fingertip_error_mm);
      if (why) std::printf("              cannot play as written: %s\n", why);
      // What the IK planned for it: press, hand and palm arrival relative to the onset, settled miss.
      if (rehearsal.motion)  // (a stream keeps no motion)
        for (const auto& t : rehearsal.motion->fret_targets())
          if (t.string == f.string && t.fret == f.fret && std::abs(t.onset_s - score.notes[i].onset_s) < 1e-3)
            std::printf(
                "              plan: pressed %+.3f s, hand %+.3f s, palm %+.3f s, released %+.3f s, settled miss %.1f "
                "mm%s\n",
                t.pressed_at_s - t.onset_s, t.hand_arrival_s - t.onset_s, t.palm_arrival_s - t.onset_s,
                t.released_s - t.onset_s, t.settled_miss_mm, t.arm_clamped ? ", arm clamped" : "");
    }
  }
  const std::size_t n = perf.notes.size();
  std::printf("%-58s %6zu notes %6.2f %% hit  (%.1f s)", name.c_str(), n,
              n ? 100.0 * static_cast<double>(hits) / static_cast<double>(n) : 100.0, secs);
  if (g_rehearse > 0)
    std::printf(
        "  [rehearsal: first plan %zu hit, kept round %d of %d; %zu of %zu passages kept, %zu notes played in them]",
        rehearsal.first_hits, rehearsal.kept_round, rehearsal.rounds_played, rehearsal.passages_kept,
        rehearsal.passages_tried, rehearsal.passage_notes);
  for (const auto& [k, v] : causes) std::printf("  [%s %zu]", k.c_str(), v);
  if (rehearsal.windows) {
    const gtr::ik::MotionSequence::SeamSpeed sp = rehearsal.windows->seam_speed();
    char where[160] = "";
    if (sp.joint >= 0)
      std::snprintf(where, sizeof where, "%s dof %d at %.3f s",
                    rehearsal.windows->skeleton().joint(sp.joint).name.c_str(), sp.dof, sp.time_s);
    std::printf("  [seams %zu: fastest joint %.0f %% of its limit%s%s; the seam adds at most %.0f %%]", sp.seams,
                100.0 * sp.ratio, where[0] ? ", " : "", where, 100.0 * sp.added_ratio);
    all.seams += sp.seams;
    all.seam_added = std::max(all.seam_added, sp.added_ratio);
    if (sp.ratio > all.seam_ratio) all.seam_ratio = sp.ratio, all.seam_where = name + " " + where;
  }
  std::printf("\n");
  if (g_why && !by_fingering.empty()) {
    std::size_t total = 0;
    for (const auto& [k, v] : by_fingering) total += v;
    std::printf("    of the misses, %zu notes the model cannot play as written:", total);
    for (const auto& [k, v] : by_fingering) std::printf("  [%s: %zu]", k.c_str(), v);
    std::printf("\n");
    for (const std::string& w : plan.warnings) std::printf("      %s\n", w.c_str());
  }
  for (const auto& [k, v] : by_fingering) all.fingering_flagged[k] += v, all.cannot_play += v;
  std::fflush(stdout);
  all.notes += n;
  all.hits += hits;
  for (const auto& [k, v] : causes) all.causes[k] += v;
}

}  // namespace

int main(int argc, char** argv) {
  std::string method = "window";
  bool misses = false, builtin_only = false;
  double tempo = 1.0;
  std::vector<std::filesystem::path> inputs;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--fingering") && i + 1 < argc)
      method = argv[++i];
    else if (!std::strcmp(argv[i], "--tempo") && i + 1 < argc)
      tempo = std::atof(argv[++i]);
    else if (!std::strcmp(argv[i], "--misses"))
      misses = true;
    else if (!std::strcmp(argv[i], "--builtin"))
      builtin_only = true;
    else if (!std::strcmp(argv[i], "--why"))
      g_why = true;
    else if (!std::strcmp(argv[i], "--rehearse") && i + 1 < argc)
      g_rehearse = std::atoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--stream"))
      g_stream = true;
    else if (!std::strcmp(argv[i], "--seams"))
      g_seams = true;
    else if (!std::strcmp(argv[i], "--param") && i + 1 < argc) {
      const std::string kv = argv[++i];
      const auto eq = kv.find('=');
      if (eq == std::string::npos) return std::fprintf(stderr, "--param NAME=VALUE\n"), 2;
      gtr::fingering::set_parameter(g_options, kv.substr(0, eq), std::atof(kv.c_str() + eq + 1));
    } else
      inputs.emplace_back(argv[i]);
  }
  if (inputs.empty() && !builtin_only) inputs.emplace_back(GTR_SHARED_CLASSTAB_MIDI);
  std::vector<std::filesystem::path> files;
  for (const auto& in : inputs) {
    if (std::filesystem::is_directory(in)) {
      for (const auto& e : std::filesystem::directory_iterator(in))
        if (e.path().extension() == ".mid") files.push_back(e.path());
    } else {
      files.push_back(in);
    }
  }
  std::sort(files.begin(), files.end());
  Totals all;
  std::printf("fingering %s, tempo x%.2f, rehearsal rounds %d\n", method.c_str(), tempo, g_rehearse);
  run("built-in Romance", gtr::builtin_romance(), method, tempo, misses, all);
  Totals files_only;
  for (const auto& f : files) {
    try {
      run(f.filename().string(), gtr::midi::read_smf_file(f.string()), method, tempo, misses, files_only);
    } catch (const std::exception& e) {
      std::printf("%-58s error: %s\n", f.filename().c_str(), e.what());
    }
  }
  if (!files.empty()) {
    std::printf("classtab-midi: %zu files, %zu notes, %.2f %% hit", files.size(), files_only.notes,
                files_only.notes ? 100.0 * static_cast<double>(files_only.hits) / static_cast<double>(files_only.notes)
                                 : 100.0);
    for (const auto& [k, v] : files_only.causes) std::printf("  [%s %zu]", k.c_str(), v);
    std::printf("\n");
    if (g_seams && g_stream)
      std::printf(
          "  seams: %zu; the fastest joint across one %.0f %% of its limit (%s); a seam adds at most %.0f %% of a "
          "limit to what "
          "the windows' own motions do there\n",
          files_only.seams, 100.0 * files_only.seam_ratio, files_only.seam_where.c_str(),
          100.0 * files_only.seam_added);
    // The misses split: notes the model cannot play as written, and the hands' own.
    const std::size_t playable = files_only.notes - files_only.cannot_play;
    std::printf("  of %zu notes, %zu the model cannot play as written; of the other %zu, %.2f %% hit (%zu misses)\n",
                files_only.notes, files_only.cannot_play, playable,
                playable ? 100.0 * static_cast<double>(files_only.hits) / static_cast<double>(playable) : 100.0,
                playable - files_only.hits);
    if (g_why) {
      std::printf("  of the misses, notes the model cannot play as written:");
      for (const auto& [k, v] : files_only.fingering_flagged) std::printf("  [%s: %zu]", k.c_str(), v);
      std::printf("\n");
    }
  }
  return 0;
}
