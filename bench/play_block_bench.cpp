// The work of `guitarist play` per audio block at a 64-frame buffer (64 / 48000 s = 1.333 ms),
// against that block's own time. What play does per block, in the order it does it:
//   - the producer (play's loop, cmd_play.cpp): Transport::take_due hands out the events that fall
//     due, each pushed into the StreamEngine's lock-free queue (the performance, the poses and the
//     contact checks are all computed before the stream starts: nothing of them runs per block);
//   - the audio thread: rtaudio_render_callback -> StreamEngine::render_interleaved, two channels,
//     which pops the block's events and renders 64 frames of the six-voice synth (GuitarSynth::render:
//     the extended Karplus-Strong strings, body filter, limiter).
// Three streams of events:
//   - BuiltIn: the built-in piece's real performance (fingering window, motion, contact check),
//     the piece looped;
//   - SixVoices: every string re-plucked every 0.4 s, staggered, so all six voices sound all the
//     time (the synth's steady worst case);
//   - Strums: a six-string strum every 16 blocks on top of SixVoices (six voice restarts in one
//     block, the callback's peak);
//   - StrumEveryBlock: a six-string strum in every block, so the mean is the heaviest block's cost
//     (timing single blocks here is useless: the thread CPU clock is a ~1.5 us system call in this VM).
// `block_time_over_work` = 1.333 ms / the measured time per block (CPU time of this one thread):
// how many times over the block's time the work fits (producer and callback together, as if one
// core did both).
// Run: build-dir/bench/play_block_bench [--benchmark_repetitions=5 --benchmark_report_aggregates_only=true]
#include <benchmark/benchmark.h>

#include <algorithm>
#include <vector>

#include "gtr/core/builtin_piece.h"
#include "gtr/core/guitar.h"
#include "gtr/fingering/handrix.h"
#include "gtr/ik/motion.h"
#include "gtr/perform/performance.h"
#include "gtr/perform/transport.h"
#include "gtr/synth/stream_engine.h"

using namespace gtr;

namespace {

constexpr double kRate = 48000.0;
constexpr unsigned kBlock = 64;
constexpr unsigned kChannels = 2;  // RealtimeOutput's default
constexpr double kBlockS = kBlock / kRate;

std::vector<SoundEvent> builtin_events(double& end_s) {
  const Fretboard board;
  const Score score = builtin_romance();
  const fingering::Plan plan = fingering::plan_window(score, board);
  const ik::Motion motion(score, plan, board);
  const perform::Performance perf = perform::perform(score, plan, motion, board);
  end_s = score.length_s + 1.5;
  return perf.events;
}

std::vector<SoundEvent> six_voices(double seconds, bool strums, int strum_every_blocks = 16) {
  std::vector<SoundEvent> ev;
  const Tuning tuning;
  int step = 0;
  double next_strum = 0.01;
  for (double t = 0.0; t < seconds; t += 0.4 / kStrings, ++step) {
    if (strums) {
      for (; next_strum < t; next_strum += strum_every_blocks * kBlockS)
        for (int s = kStrings; s >= 1; --s)
          ev.push_back({next_strum + 0.0001 * (kStrings - s), s, tuning.open(s) + 2, 0.7f, SoundKind::kPluck});
    }
    const int s = 1 + step % kStrings;
    ev.push_back(
        {t, s, tuning.open(s) + (step * 5) % 13, 0.4f + 0.06f * static_cast<float>(step % 10), SoundKind::kPluck});
  }
  std::stable_sort(ev.begin(), ev.end(), [](const SoundEvent& a, const SoundEvent& b) { return a.time_s < b.time_s; });
  return ev;
}

// One iteration = one block of play: the producer's take_due + push, then the callback.
void run_blocks(benchmark::State& state, const std::vector<SoundEvent>& events, double end_s) {
  synth::SynthConfig config;
  config.sample_rate = kRate;
  synth::StreamEngine engine(config, synth::StreamOptions{8192, 512, kChannels, 8192});
  std::vector<float> out(kBlock * kChannels);
  std::vector<SoundEvent> due;
  due.reserve(1024);
  const double lead_s = 2.0 * kBlockS + 0.010, horizon_s = 0.030;  // as cmd_play.cpp
  perform::Transport transport(events, end_s);
  transport.start(engine.time_s() + lead_s);
  std::size_t events_out = 0;
  for (auto _ : state) {
    const double now = engine.time_s();
    if (transport.finished(now)) transport.start(now + lead_s);  // loop the piece
    transport.take_due(now + lead_s + horizon_s, due);
    for (const SoundEvent& e : due) events_out += engine.push(e);
    due.clear();
    synth::rtaudio_render_callback(out.data(), nullptr, kBlock, now, 0, &engine);
    benchmark::DoNotOptimize(out.data());
    benchmark::ClobberMemory();
  }
  const double blocks = static_cast<double>(state.iterations());
  state.counters["block_time_over_work"] = benchmark::Counter(blocks * kBlockS, benchmark::Counter::kIsRate);
  state.counters["us_per_block"] =
      benchmark::Counter(blocks * 1e-6, benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  state.counters["events_per_block"] = static_cast<double>(events_out) / blocks;
  state.counters["late_events"] = static_cast<double>(engine.late_events());
}

void BM_Play64_BuiltIn(benchmark::State& state) {
  double end_s = 0.0;
  static const std::vector<SoundEvent> events = builtin_events(end_s);
  static const double end = end_s;
  run_blocks(state, events, end);
}
void BM_Play64_SixVoices(benchmark::State& state) {
  static const std::vector<SoundEvent> events = six_voices(120.0, false);
  run_blocks(state, events, 121.0);
}
void BM_Play64_Strums(benchmark::State& state) {
  static const std::vector<SoundEvent> events = six_voices(120.0, true);
  run_blocks(state, events, 121.0);
}
void BM_Play64_StrumEveryBlock(benchmark::State& state) {
  static const std::vector<SoundEvent> events = six_voices(60.0, true, 1);
  run_blocks(state, events, 61.0);
}
BENCHMARK(BM_Play64_BuiltIn)->MinTime(2.0);
BENCHMARK(BM_Play64_SixVoices)->MinTime(2.0);
BENCHMARK(BM_Play64_Strums)->MinTime(2.0);
BENCHMARK(BM_Play64_StrumEveryBlock)->MinTime(2.0);

}  // namespace

BENCHMARK_MAIN();
