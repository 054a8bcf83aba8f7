// The TF.js graph-model reader (compare's Basic Pitch model; GTR_BASIC_PITCH_MODEL makes it user
// input) on arbitrary bytes: model.json's text, a NUL, then the shard bytes. It may refuse them
// with an InputError, nothing else; a loaded graph's weights hold what their shapes say. A graph
// that loads is then run on a short window, every node evaluated (as BasicPitch's probe runs a
// user's model at load): again an InputError or a result, nothing else.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "gtr/core/error.h"
#include "tfjs_graph.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    std::size_t served = 0;
    const auto g = gtr::compare::detail::Graph::parse_bundle(
        std::string_view(reinterpret_cast<const char*>(data), size), "fuzz/model.json", &served);
    if (g.weight_elements() > served) __builtin_trap();  // an element per shard byte at most
    gtr::compare::detail::Tensor x;
    x.shape = {1, 16, 1};
    x.f.assign(16, 0.25f);
    const auto out = g.run(x, g.node_names());
    for (const auto& t : out)
      if (t.size() != (t.is_int ? t.i.size() : t.f.size())) __builtin_trap();
  } catch (const gtr::InputError&) {
  }
  return 0;
}
