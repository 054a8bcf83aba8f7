// A small XML reader for MusicXML: elements, attributes and text, with the line of each element
// for error messages. Skips the prolog, comments, processing instructions and the DOCTYPE;
// decodes the five named entities and numeric character references. Not a validating parser.
#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace gtr::tabs::xml {

struct Node {
  std::string name;
  std::vector<std::pair<std::string, std::string>> attributes;
  std::vector<Node> children;
  std::string text;      // character data directly inside, entities decoded
  std::size_t line = 1;  // where the start tag is

  const Node* child(std::string_view n) const {
    for (const Node& c : children)
      if (c.name == n) return &c;
    return nullptr;
  }
  bool has(std::string_view n) const { return child(n) != nullptr; }
  std::string child_text(std::string_view n, std::string fallback = {}) const {
    const Node* c = child(n);
    return c ? c->text : fallback;
  }
  std::string attribute(std::string_view n, std::string fallback = {}) const {
    for (auto& [k, v] : attributes)
      if (k == n) return v;
    return fallback;
  }
};

// Throws InputError naming `source` and the line of the first problem.
Node parse(std::string_view text, const std::string& source);

}  // namespace gtr::tabs::xml
