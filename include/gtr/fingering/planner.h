// The planners by method: one call that plans a score with the method the caller chose (the CLI's
// --fingering, parsed in src/app; the rehearsal's re-plans with the first plan's method).
#pragma once

#include <array>

#include "gtr/core/guitar.h"
#include "gtr/core/score.h"
#include "gtr/fingering/handrix.h"
#include "gtr/fingering/plan.h"

namespace gtr::fingering {

// Every method plan_with plans with, in the order the CLI lists them.
inline constexpr std::array<Method, 4> kPlanners{Method::kWindow, Method::kGlobal, Method::kLive, Method::kLowest};

// Plans `score` with `method` (one of kPlanners): plan_window, plan_global, plan_live or
// plan_lowest_fret. InputError for a method that is no planner (kNone, kGiven).
Plan plan_with(Method method, const Score& score, const Fretboard& board, const HandrixOptions& options);

}  // namespace gtr::fingering
