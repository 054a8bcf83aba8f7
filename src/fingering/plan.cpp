#include "gtr/fingering/plan.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace gtr::fingering {

const char* to_string(Unplayable u) {
  switch (u) {
    case Unplayable::kNone:
      return "";
    case Unplayable::kSpan:
      return "no hand can hold this chord (span too wide); least bad fingering";
    case Unplayable::kFingers:
      return "more stopped notes than fingers; least bad fingering";
    case Unplayable::kStrings:
      return "more notes than free strings; doubled a string";
  }
  return "?";
}

const char* to_string(Method m) {
  switch (m) {
    case Method::kNone:
      return "";
    case Method::kLowest:
      return "lowest";
    case Method::kWindow:
      return "window";
    case Method::kGlobal:
      return "global";
    case Method::kLive:
      return "live";
    case Method::kGiven:
      return "given";
  }
  return "?";
}

std::vector<std::vector<std::size_t>> group_events(const Score& score, double tolerance_s) {
  std::vector<std::vector<std::size_t>> events;
  for (std::size_t i = 0; i < score.notes.size(); ++i) {
    if (events.empty() || std::abs(score.notes[i].onset_s - score.notes[events.back().front()].onset_s) > tolerance_s)
      events.emplace_back();
    events.back().push_back(i);
  }
  return events;
}

std::string unplayable_warning(const Score& score, const std::vector<std::size_t>& event, Unplayable why) {
  std::string names;
  for (std::size_t idx : event) {
    if (!names.empty()) names += '+';
    names += note_name(score.notes[idx].pitch);
  }
  char buf[96];
  std::snprintf(buf, sizeof buf, " at %.3f s: ", event.empty() ? 0.0 : score.notes[event.front()].onset_s);
  return names + buf + to_string(why);
}

std::vector<std::string> unplayable_warnings(const Score& score, const Plan& plan, double chord_tolerance_s) {
  std::vector<std::string> out;
  for (const auto& ev : group_events(score, chord_tolerance_s)) {
    const auto flagged = std::find_if(ev.begin(), ev.end(), [&](std::size_t i) {
      return i < plan.notes.size() && plan.notes[i].unplayable != Unplayable::kNone;
    });
    if (flagged != ev.end()) out.push_back(unplayable_warning(score, ev, plan.notes[*flagged].unplayable));
  }
  return out;
}

}  // namespace gtr::fingering
