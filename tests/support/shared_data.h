// Where the research data of ../shared/data lives. It is never copied into the repository; tests
// that read it skip with a clear message when it is absent. GTR_SHARED_DATA overrides the path.
#pragma once

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

namespace gtr::test {

inline std::filesystem::path shared_data_dir() {
  if (const char* env = std::getenv("GTR_SHARED_DATA")) return env;
  return GTR_SHARED_DATA_DIR;
}

// The sub-folder, or an empty path when it is missing.
inline std::filesystem::path shared_folder(const std::string& name) {
  auto p = shared_data_dir() / name;
  return std::filesystem::is_directory(p) ? p : std::filesystem::path{};
}

inline std::vector<std::uint8_t> read_bytes(const std::filesystem::path& p) {
  std::ifstream f(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>()};
}

inline std::filesystem::path guitarist_binary() { return std::filesystem::path(GTR_BINARY_DIR) / "src/app/guitarist"; }

}  // namespace gtr::test

// Skips the current test when the shared folder is absent, saying which path was looked at.
#define GTR_REQUIRE_SHARED(var, name)                                                                      \
  const std::filesystem::path var = ::gtr::test::shared_folder(name);                                      \
  if (var.empty())                                                                                         \
  GTEST_SKIP() << "shared data folder '" << name << "' not found under " << ::gtr::test::shared_data_dir() \
               << " (set GTR_SHARED_DATA); skipping"
