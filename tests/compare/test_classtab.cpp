// compare(render(x), x) and compare(fluidsynth(x), x) on real guitar pieces. CI runs every sixth
// file of ../shared/data/classtab-midi (ten pieces); bench/compare_sweep runs all of them.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>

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
