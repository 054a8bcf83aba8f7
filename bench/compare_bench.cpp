// How long `compare` takes on a 3-minute piece (the target: under 5 s). The piece is a chord and
// melody study of ~2.6 notes a second, repeated to 180 s, rendered once by our synth.
// CPU time is the whole process's (compare_to_audio analyses the reference on a second thread, as
// `guitarist compare` runs it).
// For medians: --benchmark_repetitions=5 --benchmark_report_aggregates_only=true; the score
// compare is the peer to quote the audio compare against (same machine load, same run).
#include <benchmark/benchmark.h>

#include <memory>
#include <string>

#include "compare_common.h"
#include "gtr/compare/basic_pitch.h"

namespace {

gtr::Score three_minute_piece() {
  gtr::Score s;
  const std::vector<std::vector<int>> chords{
      {45, 52, 57, 60, 64}, {48, 55, 60, 64}, {43, 50, 55, 59, 67}, {40, 47, 52, 56, 59, 64}};
  const std::vector<std::vector<int>> tunes{{69, 67, 64}, {62, 60, 59}, {71, 74, 72}, {68, 71, 76}};
  for (double bar = 0; bar * 1.6 < 180.0; ++bar) {
    const auto k = static_cast<std::size_t>(bar) % chords.size();
    const double t = bar * 1.6;
    for (int p : chords[k]) s.notes.push_back({t, 1.2, p, 90, 0, 0});
    for (std::size_t i = 0; i < 3; ++i)
      s.notes.push_back({t + 0.4 * static_cast<double>(i + 1), 0.4, tunes[k][i], 90, 0, 0});
  }
  gtr::sort_notes(s);
  gtr::update_length(s);
  return s;
}

const gtr::Score& piece() {
  static const gtr::Score s = three_minute_piece();
  return s;
}
const gtr::compare::MonoAudio& audio() {
  static const gtr::compare::MonoAudio a = gtr::bench::render_with_our_synth(piece());
  return a;
}

void BM_CompareToScore_3min(benchmark::State& state) {
  const auto& a = audio();
  double f1 = 0.0;
  for (auto _ : state) {
    auto c = gtr::compare::compare_to_score(a, piece());
    f1 = c.scores.f1;
    // (Not DoNotOptimize on the double itself: with GCC its register constraint garbles it.)
    benchmark::DoNotOptimize(c.scores.matched);
  }
  state.SetLabel("f1 " + std::to_string(f1));
  state.counters["audio_s"] = a.duration_s();
  state.counters["notes"] = static_cast<double>(piece().notes.size());
}
BENCHMARK(BM_CompareToScore_3min)->Unit(benchmark::kMillisecond)->Iterations(3)->MeasureProcessCPUTime()->UseRealTime();

void BM_CompareToAudio_3min(benchmark::State& state) {
  const auto& a = audio();
  gtr::compare::CompareOptions options;
  options.run_both_sides = gtr::on_threads(2);
  double f1 = 0.0;
  for (auto _ : state) {
    auto c = gtr::compare::compare_to_audio(a, a, options);
    f1 = c.scores.f1;
    benchmark::DoNotOptimize(c.scores.matched);
  }
  state.SetLabel("f1 " + std::to_string(f1));
}
BENCHMARK(BM_CompareToAudio_3min)->Unit(benchmark::kMillisecond)->Iterations(2)->MeasureProcessCPUTime()->UseRealTime();

// The learned transcriber (Basic Pitch; target: a 3-minute audio compare under 10 s of CPU).
// Skipped, saying so, when the build did not fetch the model.
const gtr::compare::BasicPitch* model() {
  static const auto m = []() -> std::unique_ptr<gtr::compare::BasicPitch> {
    try {
      return std::make_unique<gtr::compare::BasicPitch>();
    } catch (const std::exception&) {
      return nullptr;
    }
  }();
  return m.get();
}

// Basic Pitch alone on the 3-minute render: resampling, the network, note creation.
void BM_BasicPitchTranscribe_3min(benchmark::State& state) {
  if (!model()) return state.SkipWithError("no Basic Pitch model (configure with -DGTR_FETCH_BASIC_PITCH=ON)");
  const auto& a = audio();
  std::size_t notes = 0;
  for (auto _ : state) notes = gtr::compare::transcribe_basic_pitch(a, *model()).size();
  state.counters["notes"] = static_cast<double>(notes);
}
BENCHMARK(BM_BasicPitchTranscribe_3min)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(2)
    ->MeasureProcessCPUTime()
    ->UseRealTime();

// `guitarist compare render.wav recording.wav --audio-notes piece.mid`: the reference transcribed,
// our side's notes known (what the program played).
void BM_CompareToAudioLearned_3min(benchmark::State& state) {
  if (!model()) return state.SkipWithError("no Basic Pitch model (configure with -DGTR_FETCH_BASIC_PITCH=ON)");
  const auto& a = audio();
  std::vector<gtr::compare::TimedPitch> played;
  for (const gtr::Note& n : piece().notes)
    played.push_back({n.onset_s, n.onset_s + n.duration_s, static_cast<double>(n.pitch)});
  double f1 = 0.0;
  for (auto _ : state) {
    auto c = gtr::compare::compare_to_audio_learned(a, a, *model(), state.range(0) ? &played : nullptr);
    f1 = c.scores.f1;
    benchmark::DoNotOptimize(c.scores.matched);
  }
  state.SetLabel((state.range(0) ? "our notes known, f1 " : "both transcribed, f1 ") + std::to_string(f1));
}
BENCHMARK(BM_CompareToAudioLearned_3min)
    ->Arg(1)
    ->Arg(0)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(2)
    ->MeasureProcessCPUTime()
    ->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
