// Fitting the fingering model's weights to human tabs: a structured perceptron (loss-augmented,
// AdaGrad steps, averaged) over the global mode's search, with K-fold cross-validation by piece,
// so the accuracy quoted is on pieces the fit did not see. Trains on every kind of note length a
// data folder holds (DIR, DIR/gap, DIR/legato: the same pieces), so no weight leans on one kind.
// Plain functions; main thread or any.
#pragma once

#include <array>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "gtr/core/run_tasks.h"
#include "gtr/core/score.h"
#include "gtr/fingering/evaluate.h"
#include "gtr/fingering/handrix.h"

namespace gtr::fingering {

struct FitOptions {
  int folds = 5;               // K: piece p is in fold name_hash(name) % K
  int epochs = 6;              // passes over the training pieces
  double step = 0.05;          // AdaGrad step, in cost units per event (each weight scaled by its feature's size)
  double margin = 1.0;         // loss augmentation: in training, each note off the tab's string is this much cheaper
  double finger_margin = 1.0;  // ... and each note with a finger other than the tab's
  double finger_price = 2.0;   // the tab's path: a finger other than the tab's costs this (where it gives one)
  // Another order of the training passes (0: the committed one): refits with other seeds show how
  // much of a figure is the order's luck.
  int seed = 0;
  // The main model's weights: the average of fits made with seeds seed .. seed + restarts - 1 (the
  // order's luck moves a single fit's held-out strings by about half a point).
  int restarts = 1;
  double pass_margin = 6.0;  // the finger pass's fit: loss augmentation per finger other than the tab's
  double pass_step = 0.1;    // ... its perceptron step per feature count (its weights then stand beside
                             //     the hands' time prices, too_fast_cost 1 + 20/s, as the main model's do)
  RunTasks run_folds;        // how the folds run (side by side when the caller has threads; empty: in turn)
};

// One piece in one kind of note lengths, with its truth per score note.
struct FitPiece {
  std::string name;
  std::string lengths;  // "real", "gap" or "legato" (the folder's own pieces: index.csv's durations)
  Score score;
  std::vector<TruthNote> truth;
};

// DIR's pieces (lengths from DIR/index.csv's durations column, "gap" where absent), then DIR/gap's
// and DIR/legato's where those folders exist (DIR's gap pieces are then left to DIR/gap, the same
// files). InputError if DIR holds none.
std::vector<FitPiece> load_fit_pieces(const std::filesystem::path& dir);

// The weights (detail::model_weights) fitted on `train`, starting from `start`.
HandrixOptions fit_weights(const std::vector<const FitPiece*>& train, const HandrixOptions& start,
                           const FitOptions& options);

// The finger pass's weights (gtr/fingering/finger_pass.h) fitted on `train`'s fingered notes: a
// structured perceptron over the pass's own search, on the tabs' own strings and frets, from zero.
std::array<double, finger_pass::kWeights> fit_finger_pass(const std::vector<const FitPiece*>& train,
                                                          const HandrixOptions& o, const FitOptions& options);

// fit_weights (averaged over FitOptions::restarts), then fit_finger_pass on its answer.
HandrixOptions fit_model(const std::vector<const FitPiece*>& train, const HandrixOptions& start,
                         const FitOptions& options);

// Cross-validated figures per kind of note lengths.
struct FitRow {
  std::string lengths;
  Tally lowest, window_start, global_start, window_fit, global_fit;  // start = the options before the fit
  FitRow& operator+=(const FitRow& o);                               // pools the tallies (same lengths)
};
struct FitReport {
  std::vector<FitRow> rows;  // real, gap, legato (those present)
  HandrixOptions fitted;     // fitted on every piece: what the defaults become
};
FitReport cross_validate(const std::vector<FitPiece>& pieces, const HandrixOptions& start, const FitOptions& options);

// Sets every fitted weight to its value before any fit (the design's model as set by hand, the
// learned terms 0): where `guitarist eval --fit` starts, so refitting the same data gives the same
// defaults. Other fields are left as they are.
void set_hand_set_weights(HandModel& hand);

// The fitted weights by name (as --param takes them), in the model's order.
std::vector<std::pair<std::string, double>> model_parameters(const HandModel& hand);

// The generated header include/gtr/fingering/fitted_model.h: the fitted weights as the defaults.
std::string fitted_model_header(const FitReport& report, const std::string& provenance);

}  // namespace gtr::fingering
