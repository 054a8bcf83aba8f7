// The guitar synth against STK's stk::Plucked (Debian's libstk-dev), side by side in one run:
//   - the same note stream (six strings, every string re-plucked, never silent) through both:
//     ns per voice-sample and the ratio STK / ours;
//   - ten minutes of six-string music through both (ours with the whole extended model, body and
//     limiter, via render_offline);
//   - the tuning error of each over every string and fret 0..20 at 48 kHz, measured by the tests'
//     estimator (YIN refined to the spectral peak of the fundamental).
// Run: build-dir/bench/synth_bench [--benchmark_repetitions=5]
#include <Plucked.h>
#include <Stk.h>
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "../tests/synth/pitch_estimate.h"
#include "gtr/synth/guitar_synth.h"

using namespace gtr;

namespace {

constexpr double kRate = 48000.0;
constexpr int kVoices = kStrings;

// Every string re-plucked every 0.4 s (staggered), frets walking 0..12, velocities varying:
// all six voices sound all the time, so both synths do six voices of work per sample.
std::vector<SoundEvent> note_stream(double seconds) {
  std::vector<SoundEvent> ev;
  const Tuning tuning;
  int step = 0;
  for (double t = 0.0; t < seconds; t += 0.4 / kVoices, ++step) {
    const int s = 1 + step % kVoices;
    const int fret = (step * 5) % 13;
    ev.push_back({t, s, tuning.open(s) + fret, 0.4f + 0.06f * static_cast<float>(step % 10), SoundKind::kPluck});
  }
  return ev;
}

double midi_hz(int pitch) { return 440.0 * std::pow(2.0, (pitch - 69) / 12.0); }

// STK: six Plucked strings, one per string, the same events at the same frames.
void render_stk(const std::vector<SoundEvent>& events, std::size_t frames, std::vector<float>& out) {
  stk::Stk::setSampleRate(kRate);
  std::vector<std::unique_ptr<stk::Plucked>> strings;
  for (int s = 0; s < kVoices; ++s) strings.push_back(std::make_unique<stk::Plucked>(40.0));
  out.assign(frames, 0.0f);
  std::size_t next = 0;
  for (std::size_t i = 0; i < frames; ++i) {
    while (next < events.size() && static_cast<std::size_t>(std::llround(events[next].time_s * kRate)) <= i) {
      const SoundEvent& e = events[next++];
      stk::Plucked& p = *strings[static_cast<std::size_t>(e.string - 1)];
      if (e.kind == SoundKind::kDamp)
        p.noteOff(0.5);
      else
        p.noteOn(midi_hz(e.pitch), e.velocity);
    }
    double sum = 0.0;
    for (auto& p : strings) sum += p->tick();
    out[i] = static_cast<float>(0.15 * sum);
  }
}

void render_ours(const std::vector<SoundEvent>& events, std::size_t frames, std::vector<float>& out) {
  synth::SynthConfig config;
  config.sample_rate = kRate;
  synth::GuitarSynth synth(config);
  out.assign(frames, 0.0f);
  std::span<const SoundEvent> pending(events);
  for (std::size_t pos = 0; pos < frames; pos += 256) {
    const std::size_t n = std::min<std::size_t>(256, frames - pos);
    pending = pending.subspan(synth.render(out.data() + pos, n, pending));
  }
}

template <void (*Render)(const std::vector<SoundEvent>&, std::size_t, std::vector<float>&)>
void BM_VoiceSamples(benchmark::State& state) {
  const double seconds = static_cast<double>(state.range(0));
  const auto events = note_stream(seconds);
  const auto frames = static_cast<std::size_t>(seconds * kRate);
  std::vector<float> out;
  for (auto _ : state) {
    Render(events, frames, out);
    benchmark::DoNotOptimize(out.data());
    benchmark::ClobberMemory();
  }
  const double voice_samples = static_cast<double>(frames) * kVoices * static_cast<double>(state.iterations());
  state.counters["voice_samples"] = benchmark::Counter(voice_samples, benchmark::Counter::kIsRate);
  state.counters["ns_per_voice_sample"] =
      benchmark::Counter(voice_samples * 1e-9, benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  state.counters["x_realtime"] =
      benchmark::Counter(seconds * static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}

void BM_Ours(benchmark::State& state) { BM_VoiceSamples<render_ours>(state); }
void BM_StkPlucked(benchmark::State& state) { BM_VoiceSamples<render_stk>(state); }
BENCHMARK(BM_Ours)->Arg(10)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_StkPlucked)->Arg(10)->Unit(benchmark::kMillisecond);

// Ten minutes of music through the whole offline path (render_offline: sorting, blocks, the tail).
void BM_TenMinutes_Ours(benchmark::State& state) {
  const auto events = note_stream(600.0);
  synth::SynthConfig config;
  for (auto _ : state) {
    auto out = synth::render_offline(events, config, 2.0);
    benchmark::DoNotOptimize(out.data());
  }
}
void BM_TenMinutes_StkPlucked(benchmark::State& state) {
  const auto events = note_stream(600.0);
  std::vector<float> out;
  for (auto _ : state) {
    render_stk(events, static_cast<std::size_t>(602.0 * kRate), out);
    benchmark::DoNotOptimize(out.data());
  }
}
BENCHMARK(BM_TenMinutes_Ours)->Unit(benchmark::kMillisecond)->Iterations(1);
BENCHMARK(BM_TenMinutes_StkPlucked)->Unit(benchmark::kMillisecond)->Iterations(1);

// Tuning error (cents) of one note rendered by `ours` or STK, measured like the tests do.
double tuning_cents(bool ours, int string, int pitch) {
  const double expected = midi_hz(pitch);
  const std::vector<SoundEvent> ev{{0.0, string, pitch, 0.8f, SoundKind::kPluck}};
  std::vector<float> x;
  const auto frames = static_cast<std::size_t>(1.15 * kRate);
  if (ours)
    render_ours(ev, frames, x);
  else
    render_stk(ev, frames, x);
  const auto begin = static_cast<std::size_t>(0.1 * kRate);
  const double yin = synth_test::yin_hz(x.data() + begin, 4096, kRate, expected / 1.5, expected * 1.5);
  const double hz = synth_test::fundamental_hz(x.data() + begin, static_cast<std::size_t>(kRate), kRate, yin);
  return synth_test::cents(hz, expected);
}

void print_tuning() {
  const Tuning tuning;
  for (bool ours : {true, false}) {
    double worst = 0.0, sum = 0.0;
    int worst_s = 0, worst_f = 0, n = 0;
    for (int s = 1; s <= kStrings; ++s)
      for (int fret = 0; fret <= 20; ++fret) {
        const double c = tuning_cents(ours, s, tuning.open(s) + fret);
        sum += c;
        ++n;
        if (std::fabs(c) > std::fabs(worst)) {
          worst = c;
          worst_s = s;
          worst_f = fret;
        }
      }
    std::printf(
        "tuning at 48 kHz, strings 1-6, frets 0-20: %-12s worst %+8.3f cents (string %d fret %d), mean %+8.3f\n",
        ours ? "gtr::synth" : "stk::Plucked", worst, worst_s, worst_f, sum / n);
  }
}

// Collects ns per voice-sample so main can print the ratio.
class RatioReporter : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    for (const Run& r : runs) {
      auto it = r.counters.find("ns_per_voice_sample");
      if (it == r.counters.end()) continue;
      const std::string name = r.benchmark_name();
      // With repetitions, keep the median aggregate; otherwise the single run.
      if (r.run_type == Run::RT_Aggregate && r.aggregate_name != "median") continue;
      ns_[name.substr(0, name.find('/'))] = it->second.value;
    }
    ConsoleReporter::ReportRuns(runs);
  }
  std::map<std::string, double> ns_;
};

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  print_tuning();
  RatioReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  benchmark::Shutdown();
  if (reporter.ns_.count("BM_Ours") && reporter.ns_.count("BM_StkPlucked")) {
    const double ours = reporter.ns_["BM_Ours"], stk = reporter.ns_["BM_StkPlucked"];
    std::printf("ns per voice-sample: ours %.3f, stk::Plucked %.3f, ratio STK/ours %.2fx\n", ours, stk, stk / ours);
  }
  return 0;
}
