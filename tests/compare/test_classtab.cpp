// compare(render(x), x) and compare(fluidsynth(x), x) on real guitar pieces. CI runs every sixth
// file of ../shared/data/classtab-midi (ten pieces); bench/compare_sweep runs all of them.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>

#include "compare_common.h"  // bench/: the render and what its events play, as the sweep has them
#include "gtr/compare/compare.h"
#include "gtr/midi/smf_reader.h"
#include "render_helpers.h"
#include "shared_data.h"

using namespace gtr;

namespace {

std::vector<std::filesystem::path> every_sixth(const std::filesystem::path& dir) {
  std::vector<std::filesystem::path> files;
  for (const auto& e : std::filesystem::directory_iterator(dir))
    if (e.path().extension() == ".mid") files.push_back(e.path());
  std::sort(files.begin(), files.end());
  std::vector<std::filesystem::path> subset;
  for (std::size_t i = 0; i < files.size(); i += 6) subset.push_back(files[i]);
  return subset;
}

}  // namespace

TEST(ClasstabSubset, OurRenderScoresAtLeast095) {
  GTR_REQUIRE_SHARED(dir, "classtab-midi");
  for (const auto& file : every_sixth(dir)) {
    const Score score = midi::read_smf_file(file.string());
    const auto c = compare::compare_to_score(test::render_with_our_synth(score), score);
    std::printf("  %-55s render     F1 %.3f (P %.3f R %.3f, %zu notes)\n", file.filename().c_str(), c.scores.f1,
                c.scores.precision, c.scores.recall, c.scores.reference_notes);
    EXPECT_GE(c.scores.f1, 0.95) << file;
  }
}

TEST(ClasstabSubset, FluidSynthRenderScoresAtLeast090) {
  GTR_REQUIRE_SHARED(dir, "classtab-midi");
  if (!test::have_fluidsynth()) GTEST_SKIP() << "fluidsynth or " << test::kSoundFont << " not installed";
  for (const auto& file : every_sixth(dir)) {
    const Score score = midi::read_smf_file(file.string());
    const auto c = compare::compare_to_score(test::render_with_fluidsynth(file), score);
    std::printf("  %-55s fluidsynth F1 %.3f (P %.3f R %.3f, %zu notes)\n", file.filename().c_str(), c.scores.f1,
                c.scores.precision, c.scores.recall, c.scores.reference_notes);
    EXPECT_GE(c.scores.f1, 0.90) << file;
  }
}

namespace {

std::filesystem::path classtab_file(const std::filesystem::path& dir, const std::string& name) {
  const auto path = dir / name;
  if (!std::filesystem::exists(path)) ADD_FAILURE() << path << " is gone from the shared data";
  return path;
}

}  // namespace

// Duruflé's Pie Jesu: nylon guitar and a "voice oohs" melody (GM programs 24 and 54). The voice's
// vibrato swings each of its bands 2-4x within ~0.2 s, which made onsets inside its sustained
// notes, and at their octaves, look like new notes: 197 extras, precision 0.634, F1 0.768. The
// sounding-note rule now looks at the band's level over the last 0.3 s of the note's sustain.
TEST(ClasstabHard, SustainedVoiceUnderFluidSynthIsNotHeardAsNewNotes) {
  GTR_REQUIRE_SHARED(dir, "classtab-midi");
  if (!test::have_fluidsynth()) GTEST_SKIP() << "fluidsynth or " << test::kSoundFont << " not installed";
  const auto file = classtab_file(dir, "durufle_requiem_pie_jesu.mid");
  if (!std::filesystem::exists(file)) return;
  const Score score = midi::read_smf_file(file.string());
  const auto c = compare::compare_to_score(test::render_with_fluidsynth(file), score);
  std::printf("  durufle fluidsynth F1 %.3f (P %.3f R %.3f)\n", c.scores.f1, c.scores.precision, c.scores.recall);
  EXPECT_GE(c.scores.f1, 0.90);
  EXPECT_GE(c.scores.precision, 0.80);
  EXPECT_GE(c.scores.recall, 0.95);
}

// Vivaldi RV 356 (six string parts and harpsichord, 3092 notes) on six strings: the lowest-fret
// plan cannot play every note (more than six at once, octave transpositions, and two chord notes
// put on one string, where the later pluck replaces the earlier at once). Against what the
// render's events really play, the analysis must find nearly everything; against the MIDI it
// cannot do better than what was played (the sweep's `ceil` column: 0.957 for this file).
TEST(ClasstabHard, DenseEnsembleAgainstWhatTheRenderPlays) {
  GTR_REQUIRE_SHARED(dir, "classtab-midi");
  const auto file = classtab_file(dir, "avrv356p.mid");
  if (!std::filesystem::exists(file)) return;
  const Score score = midi::read_smf_file(file.string());
  Score played;
  const auto audio = bench::render_with_our_synth(score, &played);
  const auto c = compare::compare_to_score(audio, played);
  std::printf("  avrv356p render against its events F1 %.3f (P %.3f R %.3f)\n", c.scores.f1, c.scores.precision,
              c.scores.recall);
  EXPECT_GE(c.scores.f1, 0.98);
  EXPECT_GE(c.scores.precision, 0.99);
}
