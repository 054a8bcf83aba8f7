// FABRIK Algorithm 1 and the CCD baseline on plain chains.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include "gtr/ik/fabrik.h"

namespace gtr::ik {
namespace {

std::vector<glm::dvec3> straight_chain(int joints, double bone) {
  std::vector<glm::dvec3> p;
  for (int i = 0; i < joints; ++i) p.emplace_back(bone * i, 0.0, 0.0);
  return p;
}

TEST(Fabrik, ReachesReachableTargetAndKeepsLengths) {
  auto p = straight_chain(10, 10.0);
  for (int i = 1; i < 10; ++i) p[static_cast<std::size_t>(i)].y = 0.5 * i * i;  // bent start
  std::vector<double> len;
  for (int i = 0; i < 9; ++i)
    len.push_back(glm::length(p[static_cast<std::size_t>(i + 1)] - p[static_cast<std::size_t>(i)]));
  FabrikResult r;
  FabrikChainJob job;
  job.joints_mm = p;
  job.lengths_mm = len;
  job.target_mm = {30, 40, 20};
  job.tolerance_mm = 1e-3;
  job.result = &r;
  ASSERT_TRUE(job.Validate());
  ASSERT_TRUE(job.Run());
  EXPECT_TRUE(r.reachable);
  EXPECT_TRUE(r.converged);
  EXPECT_LE(glm::length(p.back() - job.target_mm), 1e-3);
  EXPECT_EQ(p[0], glm::dvec3(0.0));
  for (int i = 0; i < 9; ++i)
    EXPECT_NEAR(glm::length(p[static_cast<std::size_t>(i + 1)] - p[static_cast<std::size_t>(i)]),
                len[static_cast<std::size_t>(i)], 1e-9);
}

TEST(Fabrik, UnreachableTargetStretchesTheChainStraightAtIt) {
  auto p = straight_chain(4, 10.0);
  p[2].y = 3.0;
  const std::array<double, 3> len{10, 10, 10};
  FabrikResult r;
  FabrikChainJob job;
  job.joints_mm = p;
  job.lengths_mm = len;
  job.target_mm = {0, 100, 0};
  job.result = &r;
  ASSERT_TRUE(job.Run());
  EXPECT_FALSE(r.reachable);
  EXPECT_FALSE(r.converged);
  EXPECT_NEAR(r.distance_mm, 70.0, 1e-9);
  for (int i = 0; i < 4; ++i) {
    EXPECT_NEAR(p[static_cast<std::size_t>(i)].x, 0.0, 1e-9);
    EXPECT_NEAR(p[static_cast<std::size_t>(i)].y, 10.0 * i, 1e-9);
  }
}

TEST(Fabrik, StraightChainSingularityIsBroken) {
  // The chain lies on the line through the target: plain FABRIK would never bend it.
  auto p = straight_chain(4, 10.0);
  const std::array<double, 3> len{10, 10, 10};
  FabrikResult r;
  FabrikChainJob job;
  job.joints_mm = p;
  job.lengths_mm = len;
  job.target_mm = {15, 0, 0};
  job.bend_hint_mm = {0, 1, 0};
  job.result = &r;
  ASSERT_TRUE(job.Run());
  EXPECT_TRUE(r.converged) << r.distance_mm;
  EXPECT_GT(p[1].y + p[2].y, 0.0);  // bent toward the hint
}

TEST(Fabrik, ValidateRejectsEachBadInput) {
  auto p = straight_chain(3, 10.0);
  const std::array<double, 2> len{10, 10};
  const std::array<double, 2> bad_len{10, 0};
  FabrikResult r;
  FabrikChainJob good;
  good.joints_mm = p;
  good.lengths_mm = len;
  good.target_mm = {5, 5, 0};
  good.result = &r;
  ASSERT_TRUE(good.Validate());
  auto j = good;
  j.result = nullptr;
  EXPECT_FALSE(j.Validate());
  j = good;
  j.lengths_mm = bad_len;
  EXPECT_FALSE(j.Validate());
  j = good;
  j.lengths_mm = std::span<const double>(len).first(1);
  EXPECT_FALSE(j.Validate());
  j = good;
  j.tolerance_mm = 0;
  EXPECT_FALSE(j.Validate());
  j = good;
  j.max_iterations = 0;
  EXPECT_FALSE(j.Validate());
  j = good;
  j.target_mm.x = std::nan("");
  EXPECT_FALSE(j.Validate());
  EXPECT_FALSE(j.Run());
  EXPECT_EQ(p[2], glm::dvec3(20, 0, 0));  // untouched
}

TEST(Ccd, TakesMoreIterationsThanFabrikOnThePapersSetup) {
  // The paper's setup: a 10-joint chain, reachable targets, tolerance 1e-3 (mm here). Targets are
  // drawn from a fixed seed anywhere within 95 % of the reach; each solve starts from the same
  // straight chain.
  std::mt19937 rng(2011);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const std::vector<double> len(9, 10.0);
  long fabrik_iterations = 0, ccd_iterations = 0;
  int solved = 0;
  for (int trial = 0; trial < 200; ++trial) {
    glm::dvec3 t;
    do t = {u(rng), u(rng), u(rng)};
    while (glm::length(t) > 1.0);
    t *= 0.95 * 90.0;
    auto pf = straight_chain(10, 10.0), pc = pf;
    FabrikResult rf, rc;
    FabrikChainJob f;
    f.joints_mm = pf;
    f.lengths_mm = len;
    f.target_mm = t;
    f.max_iterations = 10000;
    f.result = &rf;
    ASSERT_TRUE(f.Run());
    CcdChainJob c;
    c.joints_mm = pc;
    c.target_mm = t;
    c.max_iterations = 10000;
    c.result = &rc;
    ASSERT_TRUE(c.Run());
    ASSERT_TRUE(rf.converged) << trial;
    ASSERT_TRUE(rc.converged) << trial;
    for (int i = 0; i < 9; ++i)
      ASSERT_NEAR(glm::length(pc[static_cast<std::size_t>(i + 1)] - pc[static_cast<std::size_t>(i)]), 10.0, 1e-6);
    fabrik_iterations += rf.iterations;
    ccd_iterations += rc.iterations;
    ++solved;
  }
  std::printf("mean iterations over %d targets: FABRIK %.2f, CCD %.2f\n", solved,
              static_cast<double>(fabrik_iterations) / solved, static_cast<double>(ccd_iterations) / solved);
  EXPECT_LT(fabrik_iterations, ccd_iterations);
}

}  // namespace
}  // namespace gtr::ik
