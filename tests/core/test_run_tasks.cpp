// The stages' way of running independent work: in turn without a runner, side by side with the
// app's; every task once, and an exception only after all have ended.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <stdexcept>
#include <thread>
#include <vector>

#include "gtr/core/run_tasks.h"

using namespace gtr;

TEST(RunTasks, WithoutARunnerTheTasksRunInTurnOnThisThread) {
  std::vector<std::size_t> order;
  const auto me = std::this_thread::get_id();
  bool same_thread = true;
  run_tasks({}, 4, [&](std::size_t i) {
    order.push_back(i);
    same_thread = same_thread && std::this_thread::get_id() == me;
  });
  EXPECT_EQ(order, (std::vector<std::size_t>{0, 1, 2, 3}));
  EXPECT_TRUE(same_thread);
}

TEST(RunTasks, OnThreadsRunsEveryTaskOnceAndSideBySide) {
  for (int jobs : {1, 2, 8}) {
    for (std::size_t n : {0u, 1u, 5u, 40u}) {
      std::vector<std::atomic<int>> runs(n);
      std::atomic<int> running{0}, most{0};
      run_tasks(on_threads(jobs), n, [&](std::size_t i) {
        const int now = ++running;
        for (int m = most.load(); now > m && !most.compare_exchange_weak(m, now);) {
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(2));
        ++runs[i];
        --running;
      });
      for (std::size_t i = 0; i < n; ++i) EXPECT_EQ(runs[i].load(), 1) << jobs << " jobs, task " << i;
      EXPECT_LE(most.load(), jobs);
    }
  }
}

// Two jobs: each of two tasks waits for the other to have started, which in turn would never be.
TEST(RunTasks, TwoJobsRunTwoTasksAtOnce) {
  std::atomic<int> started{0};
  std::atomic<int> met{0};
  run_tasks(on_threads(2), 2, [&](std::size_t) {
    ++started;
    const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(10);
    while (started.load() < 2 && std::chrono::steady_clock::now() < until) std::this_thread::yield();
    met += started.load() == 2;
  });
  EXPECT_EQ(met.load(), 2);
}

TEST(RunTasks, AnExceptionComesOutOnceEveryTaskHasEnded) {
  std::atomic<int> ended{0};
  EXPECT_THROW(run_tasks(on_threads(2), 6,
                         [&](std::size_t i) {
                           std::this_thread::sleep_for(std::chrono::milliseconds(3));
                           ++ended;
                           if (i == 1) throw std::runtime_error("task 1");
                         }),
               std::runtime_error);
  EXPECT_EQ(ended.load(), 6);
}
