// Private: the finger pass's shapes, features and beam search, shared by planning (handrix.cpp)
// and fitting (fit.cpp).
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <vector>

#include "cost_model.h"
#include "gtr/fingering/finger_pass.h"
#include "gtr/fingering/handrix.h"

namespace gtr::fingering::detail {

// Stopped notes held as one hand shape: its spots (one per string, at most four), and per spot
// the score notes on it.
struct HeldShape {
  int n = 0;
  std::array<std::int8_t, kFingers> string{}, fret{};
  std::array<double, kFingers> first_s{}, last_s{};  // per spot: its first and last onset in the shape
  std::vector<std::vector<std::size_t>> notes;       // per spot
  double start_s = 0.0;
  // The plan's own fingers per spot when they agree within the shape (0: they do not).
  std::array<std::int8_t, kFingers> planned{};
};

// The plan's stopped notes (events: note indices per event, onset order) cut into held shapes; an
// event no hand shape holds (more spots or frets than a hand spans) is in none, its fingers stay.
std::vector<HeldShape> held_shapes(const Score& score, const Plan& plan,
                                   const std::vector<std::vector<std::size_t>>& events, double held_shape_s);

// One way to finger a shape: the finger of each spot (index may repeat on the lowest fret: a barre)
// and the hand's position (the fret under the index; each finger within a fret of its rest there).
struct ShapeFingers {
  std::array<std::int8_t, kFingers> finger{};
  int position = 1;
  std::int8_t& operator[](std::size_t k) { return finger[k]; }
  std::int8_t operator[](std::size_t k) const { return finger[k]; }
  bool operator==(const ShapeFingers&) const = default;
};
// Every way to finger shape `s`, into `out` (cleared first; a buffer reused shape after shape).
void shape_fingerings(const HeldShape& s, std::vector<ShapeFingers>& out);

// Per candidate of shape `shape` (its index in shape_fingerings): an extra cost the search adds
// (the fit's loss and truth constraint; the rehearsal's avoided fingers). +inf drops it.
using ShapeAdjust = std::function<double(std::size_t shape, const ShapeFingers& f)>;

// The cheapest chain of fingerings (one per shape) under `weights`, and its features if `phi`.
std::vector<ShapeFingers> finger_shapes(const std::vector<HeldShape>& shapes, const CostModel& model,
                                        const FingerPassOptions& options, const ShapeAdjust& adjust,
                                        std::vector<double>* phi = nullptr);

// Writes the chosen fingers into the plan (finger, hand_position, barre of each stopped note).
void apply_fingers(const std::vector<HeldShape>& shapes, const std::vector<ShapeFingers>& fingers, Plan& plan);

// The pass on a planned score: shapes, search (avoiding `avoid`'s fingers), apply. With `kept`
// (per note: a finger 1-4 to keep, else 0), the ways that keep those fingers are searched for, and
// the kept fingers stand whatever the search found (then `avoid` is not read: a file's given
// fingering is not rehearsed).
void assign_fingers(const Score& score, Plan& plan, const std::vector<std::vector<std::size_t>>& events,
                    const CostModel& model, const HandrixOptions& options,
                    const std::vector<std::int8_t>* kept = nullptr);

}  // namespace gtr::fingering::detail
