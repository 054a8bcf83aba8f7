// Scratch folders of a test program (temp/gtr_<what>_<pid>...): removed at the end of the run when
// every test passed, kept after a failure for a look. (Left behind, a few hundred runs of the suite
// had filled /tmp with 0.6 GB of renders.)
#pragma once

#include <gtest/gtest.h>

#include <filesystem>
#include <mutex>
#include <set>
#include <system_error>

namespace gtr::test {

namespace detail {

class ScratchCleanup : public ::testing::Environment {
 public:
  void add(const std::filesystem::path& dir) {
    const std::lock_guard<std::mutex> lock(mutex_);
    dirs_.insert(dir);
  }
  void TearDown() override {
    if (!::testing::UnitTest::GetInstance()->Passed()) return;
    const std::lock_guard<std::mutex> lock(mutex_);
    std::error_code ec;  // best effort: a folder a child still writes to is left
    for (const auto& d : dirs_) std::filesystem::remove_all(d, ec);
  }

 private:
  std::mutex mutex_;
  std::set<std::filesystem::path> dirs_;
};

// Registered once per program (gtest owns and deletes it), before main runs the tests.
inline ScratchCleanup* const g_scratch_cleanup =
    static_cast<ScratchCleanup*>(::testing::AddGlobalTestEnvironment(new ScratchCleanup));

}  // namespace detail

// `dir` (created if missing) is removed at the end of a run whose tests all passed.
inline std::filesystem::path removed_after_a_clean_run(const std::filesystem::path& dir) {
  std::filesystem::create_directories(dir);
  detail::g_scratch_cleanup->add(dir);
  return dir;
}

}  // namespace gtr::test
