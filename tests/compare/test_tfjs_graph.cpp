// The TF.js graph-model reader from memory (Graph::parse, the fuzz target's entry) on a tiny
// hand-written model (fuzz/seeds/tfjs_graph/tiny_graph) and on damaged variants of it: each
// refused with an InputError naming the file, nothing allocated beyond the input.
#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "gtr/core/error.h"
#include "tfjs_graph.h"

using gtr::compare::detail::Graph;
using gtr::compare::detail::Tensor;

namespace {

struct Bundle {
  nlohmann::json model;
  std::string shard;
};

Bundle tiny() {
  std::ifstream in(std::filesystem::path(GTR_SOURCE_DIR) / "fuzz/seeds/tfjs_graph/tiny_graph", std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const auto nul = bytes.find('\0');
  return {nlohmann::json::parse(bytes.substr(0, nul)), bytes.substr(nul + 1)};
}

Graph parse(const Bundle& b) {
  return Graph::parse(b.model.dump(), "/m/model.json", [&](const std::string&) { return b.shard; });
}

std::string error_of(const Bundle& b) {
  try {
    parse(b);
  } catch (const gtr::InputError& e) {
    return e.what();
  }
  return "(no error)";
}

}  // namespace

TEST(TfjsGraph, TinyModelRuns) {
  const Graph g = parse(tiny());
  EXPECT_EQ(g.weight_elements(), 6u);
  Tensor x;
  x.shape = {1, 3, 1};
  x.f = {1.0f, 2.0f, 3.0f};
  const auto out = g.run(x, {"y", "z"});
  ASSERT_EQ(out.size(), 2u);
  EXPECT_EQ(out[0].shape, (std::vector<long>{1, 3, 1}));
  EXPECT_FLOAT_EQ(out[0].f[2], 3.5f);  // y = x + 0.5
  // z = y * q, q dequantised from uint8: -1 + 0.01 * {100, 200} = {0, 1}, broadcast to [1,3,2].
  EXPECT_EQ(out[1].shape, (std::vector<long>{1, 3, 2}));
  ASSERT_EQ(out[1].f.size(), 6u);
  EXPECT_NEAR(out[1].f[4], 0.0f, 1e-6);
  EXPECT_NEAR(out[1].f[5], 3.5f, 1e-6);
}

// Broadcasting follows numpy: an empty axis against a 1 stays empty (it was widened to 1 and
// read an element the empty tensor does not have; fuzz/regressions/tfjs_graph/empty_axis_broadcast).
TEST(TfjsGraph, AnEmptyAxisBroadcastAgainstOneStaysEmpty) {
  const Graph g = parse(tiny());
  Tensor x;
  x.shape = {1, 0, 1};
  const auto out = g.run(x, {"y", "z"});
  ASSERT_EQ(out.size(), 2u);
  EXPECT_EQ(out[0].shape, (std::vector<long>{1, 0, 1}));
  EXPECT_TRUE(out[0].f.empty());
  EXPECT_EQ(out[1].shape, (std::vector<long>{1, 0, 2}));
  EXPECT_TRUE(out[1].f.empty());
}

TEST(TfjsGraph, HugeShapeIsRefusedNotAllocated) {
  Bundle b = tiny();
  b.model["weightsManifest"][0]["weights"][0]["shape"] = {1000000, 1000000};  // 1e12 elements
  const std::string msg = error_of(b);
  EXPECT_NE(msg.find("/m/model.json"), std::string::npos) << msg;
  EXPECT_NE(msg.find("more elements than its shards hold bytes"), std::string::npos) << msg;
  // Dimensions whose product overflows 64 bits are refused the same way.
  b.model["weightsManifest"][0]["weights"][0]["shape"] = {4294967296LL, 4294967296LL, 0};
  EXPECT_NE(error_of(b).find("more elements"), std::string::npos) << error_of(b);
  b.model["weightsManifest"][0]["weights"][0]["shape"] = {-1};
  EXPECT_NE(error_of(b).find("not a non-negative integer"), std::string::npos) << error_of(b);
}

TEST(TfjsGraph, DamagedModelsAreNamed) {
  auto expect = [](const Bundle& b, const char* what) {
    const std::string msg = error_of(b);
    EXPECT_NE(msg.find("/m/"), std::string::npos) << msg;
    EXPECT_NE(msg.find(what), std::string::npos) << msg;
  };
  Bundle b = tiny();
  b.shard.resize(5);
  expect(b, "truncated");
  b = tiny();
  b.shard += "xx";
  expect(b, "describes");
  b = tiny();
  b.model["modelTopology"]["node"][9]["attr"]["strides"]["list"]["i"][0] = "1x";
  expect(b, "not an integer");
  b = tiny();
  b.model["modelTopology"]["node"][9]["attr"]["strides"]["list"]["i"][0] = "99999999999999999999999";
  expect(b, "not an integer");
  b = tiny();
  b.model["modelTopology"]["node"][5]["input"] = {"x", "z"};  // y <- z <- y
  expect(b, "cycle");
  b = tiny();
  b.model["modelTopology"]["node"][6]["name"] = "y";
  expect(b, "two nodes are named y");
  b = tiny();
  b.model["modelTopology"]["node"][5]["input"] = {"x", "nowhere"};
  expect(b, "unknown input nowhere");
  b = tiny();
  b.model["modelTopology"]["node"] = 3;
  expect(b, "unexpected structure");
}

TEST(TfjsGraph, LongChainDoesNotOverflowTheStack) {
  // 200,000 Identity nodes in a chain: ordered without recursion.
  Bundle b = tiny();
  auto& nodes = b.model["modelTopology"]["node"];
  std::string prev = "x";
  for (int k = 0; k < 200000; ++k) {
    const std::string name = "i" + std::to_string(k);
    nodes.push_back({{"name", name}, {"op", "Identity"}, {"input", {prev}}});
    prev = name;
  }
  const Graph g = parse(b);
  Tensor x;
  x.shape = {1, 1, 1};
  x.f = {2.0f};
  EXPECT_FLOAT_EQ(g.run(x, {prev}).at(0).f.at(0), 2.0f);
}
