// A reader and interpreter of TensorFlow.js graph models (model.json: a GraphDef topology and a
// weights manifest; the weights in binary shards beside it), for the ops Basic Pitch's graph uses:
// convolutions (plain and fused with bias and ReLU), the shape and slicing ops of its CQT and
// harmonic stacking, element-wise maths and reductions. float32 and int32 tensors; the manifest's
// quantised float weights (uint8/uint16 with min/scale, float16) are dequantised on load.
// Why an interpreter, not hand-written layers: the graph is the model, so a different export of
// the same model (or a retrained one) runs without code changes, and nothing is copied by hand.
// Private to src/compare. A Graph is immutable after loading; run() may be called from any thread.
#pragma once

#include <cstddef>
#include <functional>
#include <map>
#include <string>
#include <string_view>
#include <vector>

namespace gtr::compare::detail {

struct Tensor {
  std::vector<long> shape;
  bool is_int = false;
  std::vector<float> f;  // when !is_int
  std::vector<long> i;   // when is_int
  std::size_t size() const;
};

class Graph {
 public:
  // Reads `dir`/model.json and its weight shards. Throws gtr::InputError naming the file (and
  // what is wrong with it: unreadable, not JSON, a shard shorter than its manifest, an op this
  // interpreter does not know).
  static Graph load(const std::string& dir);

  // The same from memory (the fuzz target's entry): `json_text` is model.json's text, named
  // `json_path` in errors; `read_shard` returns the bytes of a shard the manifest names (a path
  // relative to model.json's folder) or throws InputError naming it. A shape is refused when it
  // holds more elements than the shards hold bytes, so nothing is allocated beyond the input.
  static Graph parse(const std::string& json_text, const std::string& json_path,
                     const std::function<std::string(const std::string& shard)>& read_shard);

  // The fuzz target's input format, also replayed by tests/readers: model.json's text, a NUL byte,
  // then the bytes every shard path of the manifest reads (named `name` in errors). `served`, when
  // given, receives how many shard bytes were read in all.
  static Graph parse_bundle(std::string_view bytes, const std::string& name, std::size_t* served = nullptr) {
    const auto nul = bytes.find('\0');
    const std::string json(bytes.substr(0, nul));
    const std::string shard = nul == std::string_view::npos ? std::string() : std::string(bytes.substr(nul + 1));
    return parse(json, name, [&](const std::string&) {
      if (served) *served += shard.size();
      return shard;
    });
  }

  // How many elements the graph's constants hold in all.
  std::size_t weight_elements() const {
    std::size_t n = 0;
    for (const Tensor& t : constants_) n += t.is_int ? t.i.size() : t.f.size();
    return n;
  }

  // Every node's name, in an order where inputs come first.
  std::vector<std::string> node_names() const {
    std::vector<std::string> names;
    for (const Node& n : nodes_) names.push_back(n.name);
    return names;
  }

  // Evaluates the nodes named in `outputs` with `input` fed to the graph's only placeholder.
  // A graph that cannot run (shapes that do not fit its ops, a tensor of more than 2^26 elements)
  // throws InputError naming model.json and the node.
  std::vector<Tensor> run(const Tensor& input, const std::vector<std::string>& outputs) const;

 private:
  struct Node {
    std::string name, op;
    std::vector<int> inputs;                                  // node indices
    std::map<std::string, std::vector<long>> ints;            // integer and integer-list attributes
    std::map<std::string, std::vector<std::string>> strings;  // string and string-list attributes
    int constant = -1;                                        // index into constants_
  };
  std::vector<Node> nodes_;  // in an order where inputs come first
  std::vector<Tensor> constants_;
  std::map<std::string, int> by_name_;
  int placeholder_ = -1;
  std::string file_;
};

}  // namespace gtr::compare::detail
