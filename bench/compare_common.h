// Shared by the compare benchmark and sweep: our synth playing the ideal performance of the
// lowest-fret plan (as `guitarist render --performance ideal --fingering lowest`: every note sounds
// as written, no simulated hands) and FluidSynth through its documented command line.
#pragma once

#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "gtr/compare/compare.h"
#include "gtr/core/guitar.h"
#include "gtr/fingering/handrix.h"
#include "gtr/fingering/lowest_fret.h"
#include "gtr/ik/motion.h"
#include "gtr/perform/ideal_performance.h"
#include "gtr/perform/performance.h"
#include "gtr/synth/guitar_synth.h"

namespace gtr::bench {

// What a list of sound events plays, as a score: each pluck, ringing until the next event on its
// string (at most 4 s). A pluck another event on its string replaces within kUnheard_s sounds not
// at all (a plan that puts two notes of a chord on one string plays only the last: the synth
// restarts the string) and is left out.
inline constexpr double kUnheard_s = 0.005;
inline Score sounded_notes(const std::vector<SoundEvent>& events) {
  Score sounded;
  for (std::size_t i = 0; i < events.size(); ++i) {
    const SoundEvent& e = events[i];
    if (e.kind != SoundKind::kPluck) continue;
    double end = e.time_s + 4.0;
    for (std::size_t j = i + 1; j < events.size(); ++j)
      if (events[j].string == e.string) {
        end = std::min(end, events[j].time_s);
        break;
      }
    if (end - e.time_s < kUnheard_s) continue;
    sounded.notes.push_back(
        {e.time_s, std::max(0.02, end - e.time_s), e.pitch, static_cast<int>(e.velocity * 127.0f), 0, 0});
  }
  sort_notes(sounded);
  update_length(sounded);
  return sounded;
}

// `sounded`, when given, receives what the events play (sounded_notes): the notes a six-string
// plan cannot hold (more than six at once) are not among them. `tail_s`: rendered past the last
// event (`guitarist render` keeps 2 s), then the silent end trimmed as load_audio trims it.
inline compare::MonoAudio render_with_our_synth(Score score, Score* sounded = nullptr,
                                                synth::StringSet strings = synth::StringSet::kNylon,
                                                double tail_s = 1.5) {
  const Fretboard board;
  sort_notes(score);
  fit_to_range(score, board, OutOfRange::kTranspose, "bench");
  const auto plan = fingering::plan_lowest_fret(score, board);
  const auto events = perform::ideal_performance(score, plan, board);
  if (sounded) *sounded = sounded_notes(events);
  compare::MonoAudio audio;
  synth::SynthConfig config;
  config.strings = strings;
  audio.samples = synth::render_offline(events, config, tail_s);
  compare::trim_silent_tail(audio);
  return audio;
}

// What `guitarist render` plays by default: the window plan through the simulated hands. Besides
// the audio, `sounded` receives what the performance says sounded (sounded_notes) and `perf_f1`
// the performance's own F1 against the score.
inline compare::MonoAudio render_with_hands(Score score, Score& sounded, double& perf_f1) {
  const Fretboard board;
  sort_notes(score);
  fit_to_range(score, board, OutOfRange::kTranspose, "bench");
  const auto plan = fingering::plan_window(score, board);
  const ik::Motion motion(score, plan, board);
  const perform::Performance perf = perform::perform(score, plan, motion, board);
  perf_f1 = perf.summary.f1;
  sounded = sounded_notes(perf.events);
  compare::MonoAudio audio;
  audio.samples = synth::render_offline(perf.events, synth::SynthConfig{}, 1.5);
  compare::trim_silent_tail(audio);
  return audio;
}

// fluidsynth -ni -F ref.wav -r 48000 -R 0 -C 0 /usr/share/sounds/sf2/FluidR3_GM.sf2 file.mid
// (with `effects`, FluidSynth's default reverb and chorus stay on: no -R 0 -C 0).
// With `cache_dir`, the WAV is kept there as <stem>.fluid.wav (<stem>.fluidfx.wav) and reused.
inline bool render_with_fluidsynth(const std::filesystem::path& midi, compare::MonoAudio& out,
                                   const std::string& cache_dir = {}, bool effects = false) {
  std::filesystem::path wav;
  if (!cache_dir.empty()) {
    std::filesystem::create_directories(cache_dir);
    wav = std::filesystem::path(cache_dir) / (midi.stem().string() + (effects ? ".fluidfx.wav" : ".fluid.wav"));
    if (std::filesystem::exists(wav)) {
      out = compare::load_audio(wav.string());
      return true;
    }
  } else {
    wav = std::filesystem::temp_directory_path() / ("gtr_sweep_" + std::to_string(::getpid()) + ".wav");
  }
  const std::string cmd = "fluidsynth -ni -F '" + wav.string() + "' -r 48000 " + (effects ? "" : "-R 0 -C 0 ") +
                          "/usr/share/sounds/sf2/FluidR3_GM.sf2 '" + midi.string() + "' >/dev/null 2>&1";
  if (std::system(cmd.c_str()) != 0) return false;
  out = compare::load_audio(wav.string());
  if (cache_dir.empty()) std::filesystem::remove(wav);
  return true;
}

}  // namespace gtr::bench
