// A comparison in one line for test failure messages: its F1 and every error.
#pragma once

#include <sstream>
#include <string>

#include "gtr/compare/compare.h"

namespace gtr::test {

inline std::string describe(const compare::Comparison& c) {
  std::ostringstream o;
  o << "F1 " << c.scores.f1 << ", errors:";
  for (const auto& e : c.errors)
    o << " [" << e.time_s << " " << compare::to_string(e.kind) << " " << e.expected_pitch << "->" << e.found_pitch
      << "]";
  return o.str();
}

}  // namespace gtr::test
