#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "gtr/core/error.h"
#include "gtr/midi/smf_reader.h"
#include "gtr/tabs/musicxml.h"
#include "gtr/tabs/tab_reader.h"
#include "shared_data.h"
#include "tfjs_graph.h"

namespace fs = std::filesystem;

namespace {

std::vector<fs::path> inputs(const std::string& target) {
  std::vector<fs::path> out;
  const fs::path dir = fs::path(GTR_SOURCE_DIR) / "fuzz" / "regressions" / target;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.is_regular_file() && e.path().filename() != ".gitkeep") out.push_back(e.path());
  const fs::path seeds = fs::path(GTR_SOURCE_DIR) / "fuzz" / "seeds" / target;
  if (fs::is_directory(seeds))
    for (const auto& e : fs::directory_iterator(seeds)) out.push_back(e.path());
  return out;
}

// Reading may succeed or throw InputError; any other outcome (a crash, another exception) fails.
template <typename F>
void replay(const std::string& target, F read) {
  for (const fs::path& p : inputs(target)) {
    const auto bytes = gtr::test::read_bytes(p);
    try {
      gtr::Score s = read(bytes, p.string());
      for (const gtr::Note& n : s.notes) {
        EXPECT_GE(n.duration_s, 0.0) << p;
        EXPECT_TRUE(n.pitch >= 0 && n.pitch <= 127) << p;
      }
    } catch (const gtr::InputError& e) {
      EXPECT_NE(std::string(e.what()).find(p.string()), std::string::npos)
          << "error does not name the file: " << e.what();
    }
  }
}

std::string_view text(const std::vector<std::uint8_t>& b) {
  return {reinterpret_cast<const char*>(b.data()), b.size()};
}

}  // namespace

TEST(FuzzRegressions, Smf) {
  replay("smf", [](const auto& b, const std::string& name) { return gtr::midi::read_smf(b, name); });
}

TEST(FuzzRegressions, AsciiTab) {
  replay("ascii_tab", [](const auto& b, const std::string& name) { return gtr::tabs::read_ascii_tab(text(b), name); });
}

TEST(FuzzRegressions, MusicXml) {
  replay("musicxml", [](const auto& b, const std::string& name) { return gtr::tabs::read_musicxml(text(b), name); });
}

// compare's TF.js model reader: model.json's text, a NUL, the shard bytes (fuzz/fuzz_tfjs_graph.cpp).
TEST(FuzzRegressions, TfjsGraph) {
  for (const fs::path& p : inputs("tfjs_graph")) {
    const auto bytes = gtr::test::read_bytes(p);
    try {
      std::size_t served = 0;
      const auto g = gtr::compare::detail::Graph::parse_bundle(text(bytes), p.string(), &served);
      EXPECT_LE(g.weight_elements(), served) << p;
      gtr::compare::detail::Tensor x;  // run as the fuzz target runs it
      x.shape = {1, 16, 1};
      x.f.assign(16, 0.25f);
      for (const auto& t : g.run(x, g.node_names())) EXPECT_EQ(t.size(), t.is_int ? t.i.size() : t.f.size()) << p;
    } catch (const gtr::InputError& e) {
      EXPECT_NE(std::string(e.what()).find(p.string()), std::string::npos)
          << "error does not name the file: " << e.what();
    }
  }
}
