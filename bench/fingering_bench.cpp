// Fingering speed on a 10,000-note piece: lowest-fret baseline, window mode (W = 8), global mode, and the live decision
// per note (its 99th percentile measured here and reported as the counter p99_us).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <random>
#include <vector>

#include "gtr/fingering/handrix.h"
#include "gtr/fingering/lowest_fret.h"

namespace {

using namespace gtr;
using namespace gtr::fingering;

// A deterministic piece shaped like the classical repertoire: a bass note every beat, arpeggios
// of a chord shape in between, a melody on the treble, now and then a block chord; 10,000 notes.
Score make_piece(std::size_t notes = 10000) {
  std::mt19937 rng(12345);
  const int roots[] = {40, 45, 43, 38 + 12, 41, 47, 45, 52};
  const int shapes[][3] = {{7, 12, 16}, {4, 7, 12}, {3, 7, 12}, {5, 9, 12}};
  Score s;
  double t = 0.0;
  std::size_t bar = 0;
  while (s.notes.size() < notes) {
    const int root = roots[bar % 8];
    const int* shape = shapes[(bar / 2) % 4];
    for (int beat = 0; beat < 4 && s.notes.size() < notes; ++beat) {
      s.notes.push_back({t, 0.9, root + (beat % 2 ? 7 : 0), 80});
      if (rng() % 5 == 0) {  // a block chord
        for (int k = 0; k < 3; ++k) s.notes.push_back({t, 0.5, root + 12 + shape[k], 80});
      }
      for (int k = 0; k < 3 && s.notes.size() < notes; ++k)
        s.notes.push_back({t + 0.1 * (k + 1), 0.3, root + 12 + shape[(beat + k) % 3] + (rng() % 3 == 0 ? 12 : 0), 80});
      t += 0.4;
    }
    ++bar;
  }
  s.notes.resize(notes);
  sort_notes(s);
  return s;
}

const Score& piece() {
  static const Score s = make_piece();
  return s;
}

// The lowest-fret baseline on the same piece: the machine is shared, so the window's time is also
// reported as a ratio to this one measured in the same run.
void BM_Lowest(benchmark::State& state) {
  const Fretboard board;
  for (auto _ : state) benchmark::DoNotOptimize(plan_lowest_fret(piece(), board));
  state.counters["notes"] = static_cast<double>(piece().notes.size());
}
BENCHMARK(BM_Lowest)->Unit(benchmark::kMillisecond);

void BM_Window(benchmark::State& state) {
  const Fretboard board;
  HandrixOptions o;
  o.lookahead = static_cast<int>(state.range(0));
  for (auto _ : state) benchmark::DoNotOptimize(plan_window(piece(), board, o));
  state.counters["notes"] = static_cast<double>(piece().notes.size());
}
BENCHMARK(BM_Window)->Arg(8)->Unit(benchmark::kMillisecond);

void BM_Global(benchmark::State& state) {
  const Fretboard board;
  for (auto _ : state) benchmark::DoNotOptimize(plan_global(piece(), board));
  state.counters["notes"] = static_cast<double>(piece().notes.size());
}
BENCHMARK(BM_Global)->Unit(benchmark::kMillisecond);

// Arg 0: each note placed around the chord's earlier ones; 1: the chord re-solved per note
// (HandrixOptions::live_revise_chord, what plan_live does).
void BM_LiveNote(benchmark::State& state) {
  const Fretboard board;
  const Score& s = piece();
  HandrixOptions o;
  o.live_revise_chord = state.range(0) != 0;
  LiveFingerer live(board, o);
  std::vector<double> ns;
  ns.reserve(s.notes.size());
  std::size_t i = 0;
  double offset = 0.0;
  for (auto _ : state) {
    if (i == s.notes.size()) i = 0, offset += s.notes.back().onset_s + 1.0;
    const Note& n = s.notes[i++];
    const auto a = std::chrono::steady_clock::now();
    benchmark::DoNotOptimize(live.on_note(n.pitch, n.onset_s + offset, n.velocity));
    const auto b = std::chrono::steady_clock::now();
    if (ns.size() < ns.capacity()) ns.push_back(std::chrono::duration<double, std::nano>(b - a).count());
  }
  std::sort(ns.begin(), ns.end());
  if (!ns.empty()) {
    state.counters["p99_us"] = ns[static_cast<std::size_t>(0.99 * static_cast<double>(ns.size() - 1))] / 1000.0;
    state.counters["max_us"] = ns.back() / 1000.0;
  }
}
BENCHMARK(BM_LiveNote)->Arg(0)->Arg(1);

}  // namespace

BENCHMARK_MAIN();
