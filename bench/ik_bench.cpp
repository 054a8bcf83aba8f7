// ik_bench: FABRIK against CCD on the FABRIK paper's setup (a 10-joint chain, reachable targets,
// tolerance 1e-3 mm), both in the same harness; and a full two-arm, ten-finger constrained pose.
//   build-ik/bench/ik_bench --benchmark_counters_tabular=true
#include <benchmark/benchmark.h>

#include <cmath>
#include <random>
#include <vector>

#include "gtr/core/builtin_piece.h"
#include "gtr/fingering/lowest_fret.h"
#include "gtr/ik/fabrik.h"
#include "gtr/ik/motion.h"

namespace {

using gtr::ik::CcdChainJob;
using gtr::ik::FabrikChainJob;
using gtr::ik::FabrikResult;

// 200 reachable targets within 95 % of the chain's reach, fixed seed (as the tests use).
const std::vector<glm::dvec3>& targets() {
  static const std::vector<glm::dvec3> t = [] {
    std::mt19937 rng(2011);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    std::vector<glm::dvec3> out;
    while (out.size() < 200) {
      glm::dvec3 v(u(rng), u(rng), u(rng));
      if (glm::length(v) <= 1.0) out.push_back(v * (0.95 * 90.0));
    }
    return out;
  }();
  return t;
}

std::vector<glm::dvec3> straight_chain() {
  std::vector<glm::dvec3> p;
  for (int i = 0; i < 10; ++i) p.emplace_back(10.0 * i, 0.0, 0.0);
  return p;
}

void BM_Fabrik10Joints(benchmark::State& state) {
  const std::vector<double> len(9, 10.0);
  std::size_t k = 0;
  long iterations = 0, solves = 0;
  std::vector<glm::dvec3> p;
  for (auto _ : state) {
    p = straight_chain();
    FabrikResult r;
    FabrikChainJob job;
    job.joints_mm = p;
    job.lengths_mm = len;
    job.target_mm = targets()[k++ % targets().size()];
    job.tolerance_mm = 1e-3;
    job.max_iterations = 10000;
    job.result = &r;
    job.Run();
    benchmark::DoNotOptimize(p.data());
    iterations += r.iterations;
    ++solves;
  }
  state.counters["iterations"] = static_cast<double>(iterations) / static_cast<double>(solves);
}
BENCHMARK(BM_Fabrik10Joints);

void BM_Ccd10Joints(benchmark::State& state) {
  std::size_t k = 0;
  long iterations = 0, solves = 0;
  std::vector<glm::dvec3> p;
  for (auto _ : state) {
    p = straight_chain();
    FabrikResult r;
    CcdChainJob job;
    job.joints_mm = p;
    job.target_mm = targets()[k++ % targets().size()];
    job.tolerance_mm = 1e-3;
    job.max_iterations = 10000;
    job.result = &r;
    job.Run();
    benchmark::DoNotOptimize(p.data());
    iterations += r.iterations;
    ++solves;
  }
  state.counters["iterations"] = static_cast<double>(iterations) / static_cast<double>(solves);
}
BENCHMARK(BM_Ccd10Joints);

// pose(t) of the built-in Romance (lowest-fret plan): both arms, ten constrained fingers, the palm
// sub-base step where needed, at times spread over the piece.
void BM_FullTwoArmPose(benchmark::State& state) {
  static const gtr::Score score = gtr::builtin_romance();
  static const gtr::Fretboard board;
  static const gtr::fingering::Plan plan = gtr::fingering::plan_lowest_fret(score, board);
  static const gtr::ik::Motion motion(score, plan, board);
  gtr::ik::MotionFrame f;
  int k = 0;
  for (auto _ : state) {
    motion.pose(std::fmod(0.0137 * k++, motion.duration_s()), f);
    benchmark::DoNotOptimize(f.state.tip_world_mm[0][1].x);
  }
}
BENCHMARK(BM_FullTwoArmPose)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
