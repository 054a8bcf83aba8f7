// Renders for the comparison tests: our synth through the lowest-fret plan (as `guitarist render`
// does), and FluidSynth when it is installed.
#pragma once

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "gtr/compare/compare.h"
#include "gtr/core/guitar.h"
#include "gtr/fingering/lowest_fret.h"
#include "gtr/midi/smf_writer.h"
#include "gtr/perform/ideal_performance.h"
#include "gtr/synth/guitar_synth.h"
#include "scratch.h"

namespace gtr::test {

inline compare::MonoAudio render_with_our_synth(Score score) {
  const Fretboard board;
  sort_notes(score);
  fit_to_range(score, board, OutOfRange::kTranspose, "test");
  const auto plan = fingering::plan_lowest_fret(score, board);
  const auto events = perform::ideal_performance(score, plan, board);
  compare::MonoAudio audio;
  audio.samples = synth::render_offline(events, synth::SynthConfig{}, 1.5);
  compare::trim_silent_tail(audio);
  return audio;
}

inline const char* kSoundFont = "/usr/share/sounds/sf2/FluidR3_GM.sf2";

inline bool have_fluidsynth() {
  return std::filesystem::exists(kSoundFont) && std::system("command -v fluidsynth >/dev/null 2>&1") == 0;
}

inline std::filesystem::path scratch_dir() {
  return gtr::test::removed_after_a_clean_run(std::filesystem::temp_directory_path() /
                                              ("gtr_compare_test_" + std::to_string(::getpid())));
}

// The documented reference rendering: fluidsynth -ni -F ref.wav -r 48000 -R 0 -C 0 FluidR3_GM.sf2 file.mid
inline compare::MonoAudio render_with_fluidsynth(const std::filesystem::path& midi) {
  const auto wav = scratch_dir() / (midi.stem().string() + ".fluid.wav");
  const std::string cmd = "fluidsynth -ni -F '" + wav.string() + "' -r 48000 -R 0 -C 0 " + kSoundFont + " '" +
                          midi.string() + "' >/dev/null 2>&1";
  EXPECT_EQ(std::system(cmd.c_str()), 0) << cmd;
  compare::MonoAudio audio = compare::load_audio(wav.string());
  std::filesystem::remove(wav);
  return audio;
}

inline compare::MonoAudio render_with_fluidsynth(const Score& score, const std::string& name) {
  const auto mid = scratch_dir() / (name + ".mid");
  const auto bytes = midi::write_smf(score);
  std::ofstream(mid, std::ios::binary)
      .write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
  compare::MonoAudio audio = render_with_fluidsynth(mid);
  std::filesystem::remove(mid);
  return audio;
}

}  // namespace gtr::test
