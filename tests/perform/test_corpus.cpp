// The bar on real pieces: every guitar piece of ../shared/data/classtab-midi played by the
// hands at its written tempo, rehearsed as `guitarist render` does by default, hits at least 99 % of
// the notes the model can play as written. The notes it cannot (a unison on one string, a string
// shared in a chord, a chord no hand holds: perform::cannot_play) are reported with their reason
// and counted apart. Skipped when the shared data is absent, and under the sanitizers (a minute of
// CPU in the plain build; the sanitizer jobs run the same code through the smaller tests).
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "gtr/core/guitar.h"
#include "gtr/perform/rehearse.h"
#include "midi_piece.h"
#include "shared_data.h"
#include "slowdown.h"

using namespace gtr;
namespace fs = std::filesystem;

namespace {

// Not a guitar piece: Vivaldi's RV 356 sequenced for a string ensemble (15 tracks, chords of more
// notes than strings, spans no hand holds). It goes through tab and render in app.Cli's corpus test.
bool ensemble_arrangement(const std::string& name) { return name == "avrv356p.mid"; }

constexpr int kRenderRehearsalRounds = 6;  // src/app/pipeline.h kDefaultRehearsalRounds

}  // namespace

TEST(Corpus, GuitarPiecesHitAtLeast99PercentOfTheNotesTheModelCanPlay) {
#if defined(GTR_TEST_ASAN) || defined(GTR_TEST_TSAN)
  GTEST_SKIP() << "a minute of CPU in the plain build: not run under the sanitizers";
#endif
  GTR_REQUIRE_SHARED(dir, "classtab-midi");
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().extension() == ".mid" && !ensemble_arrangement(e.path().filename().string()))
      files.push_back(e.path());
  std::sort(files.begin(), files.end());
  ASSERT_GE(files.size(), 50u);
  const Fretboard board;
  std::size_t notes = 0, hits = 0, cannot = 0;
  for (const fs::path& file : files) {
    const Score score = test::midi_piece(file, board);
    const perform::Rehearsal r =
        perform::rehearse(score, board, fingering::Method::kWindow, {}, kRenderRehearsalRounds);
    std::size_t file_cannot = 0;
    for (std::size_t i = 0; i < r.performance.notes.size(); ++i)
      if (const char* why = perform::cannot_play(r.plan.notes[i], r.performance.notes[i])) {
        EXPECT_NE(std::string(why), "") << file.filename() << " note " << i;
        ++file_cannot;
      }
    notes += score.notes.size();
    hits += r.performance.summary.hits;
    cannot += file_cannot;
    std::printf("%-55s %5zu notes %5zu hit, %3zu cannot be played as written\n", file.filename().c_str(),
                score.notes.size(), r.performance.summary.hits, file_cannot);
  }
  const double playable = static_cast<double>(notes - cannot);
  std::printf(
      "%zu pieces, %zu notes: %.2f %% hit; %zu the model cannot play as written; of the other %.0f, %.2f %% hit\n",
      files.size(), notes, 100.0 * static_cast<double>(hits) / static_cast<double>(notes), cannot, playable,
      100.0 * static_cast<double>(hits) / playable);
  EXPECT_GE(static_cast<double>(hits) / playable, 0.99);
  // And of all the notes, near the figure measured: 99.00 % on 2026-12-19 at 6 rounds with the
  // hand-set fingering weights; 98.79 % with the weights fitted to human tabs (2026-12-24: more
  // shifts, as the players make them, and a few more the hands make too slowly).
  EXPECT_GE(static_cast<double>(hits) / static_cast<double>(notes), 0.987);
}
