#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>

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

// Written a piece at a time: nothing at the final name until the commit, then all the pieces; an
// uncommitted writer (an error on the way) leaves neither the file nor its temporary.
TEST(AtomicFile, AWriterInPiecesAppearsWholeAtItsCommitOrNotAtAll) {
  fs::path dir = fs::temp_directory_path() / ("gtr_atomic_pieces_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const std::string path = (dir / "out.txt").string();
  {
    gtr::AtomicFileWriter w(path);
    w.write("one ");
    w.write("two\n");
    EXPECT_FALSE(fs::exists(path));
    w.commit();
    EXPECT_THROW(w.write("three"), gtr::InputError);
  }
  std::ifstream f(path);
  std::string all((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  EXPECT_EQ(all, "one two\n");
  {
    gtr::AtomicFileWriter w((dir / "abandoned.txt").string());
    w.write("half");
  }
  std::size_t files = 0;
  for (auto& e : fs::directory_iterator(dir)) files += e.is_regular_file();
  EXPECT_EQ(files, 1u);
  EXPECT_THROW(gtr::AtomicFileWriter("/nonexistent-folder-xyz/out.txt"), gtr::InputError);
  fs::remove_all(dir);
}
