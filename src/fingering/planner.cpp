#include "gtr/fingering/planner.h"

#include <string>

#include "gtr/core/error.h"
#include "gtr/fingering/lowest_fret.h"

namespace gtr::fingering {

Plan plan_with(Method method, const Score& score, const Fretboard& board, const HandrixOptions& options) {
  switch (method) {
    case Method::kLowest:
      return plan_lowest_fret(score, board);
    case Method::kWindow:
      return plan_window(score, board, options);
    case Method::kGlobal:
      return plan_global(score, board, options);
    case Method::kLive:
      return plan_live(score, board, options);
    case Method::kNone:
    case Method::kGiven:
      break;
  }
  throw InputError(std::string("plan_with: the method '") + to_string(method) +
                   "' is no planner (window, global, live, lowest)");
}

}  // namespace gtr::fingering
