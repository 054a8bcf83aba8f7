#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "gtr/core/atomic_file.h"
#include "gtr/core/error.h"

namespace fs = std::filesystem;

TEST(AtomicFile, WritesWholeFileAndLeavesNoTemporary) {
  fs::path dir = fs::temp_directory_path() / ("gtr_atomic_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const std::string path = (dir / "out.txt").string();
  gtr::write_file_atomically(path, "hello\n");
  std::ifstream f(path);
  std::string line;
  std::getline(f, line);
  EXPECT_EQ(line, "hello");
  std::size_t files = 0;
  for (auto& e : fs::directory_iterator(dir)) files += e.is_regular_file();
  EXPECT_EQ(files, 1u);
  fs::remove_all(dir);
}

TEST(AtomicFile, MissingFolderIsAClearError) {
  try {
    gtr::write_file_atomically("/nonexistent-folder-xyz/out.txt", "x");
    FAIL();
  } catch (const gtr::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent-folder-xyz/out.txt"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("does not exist"), std::string::npos);
  }
}
