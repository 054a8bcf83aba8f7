// Evaluation of fingering plans against human tabs (the format of ../shared/data/classtab: NAME.mid
// with NAME.truth.csv, header onset_s,pitch,string,fret,finger). Plain functions; main thread or any.
#pragma once

#include <cstdint>
#include <filesystem>
#include <map>
#include <string>
#include <string_view>
#include <vector>

#include "gtr/fingering/handrix.h"
#include "gtr/fingering/plan.h"
#include "gtr/fingering/planner.h"

namespace gtr::fingering {

// One row of NAME.truth.csv.
struct TruthNote {
  double onset_s = 0.0;
  int pitch = 0;
  int string = 0;   // 1..6
  int fret = 0;     // 0 = open
  int finger = -1;  // 0..4, -1 where the tab gives none
};

// A truth note matches a score note of its pitch at this key: onsets in the data are whole MIDI
// ticks of 1/960 s, matched to the millisecond.
std::int64_t onset_key(double onset_s);

// Reads a truth CSV. Throws InputError naming the file and line on anything malformed.
std::vector<TruthNote> read_truth_csv(const std::filesystem::path& path);

// The documented, deterministic split of a data folder: name_hash (FNV-1a, 32 bit) of NAME (the
// file name without extension, as bytes); an even hash puts the piece in the TUNE part, odd in
// HELD-OUT. The fit's folds (fit.h) are name_hash % K.
std::uint32_t name_hash(std::string_view name);
enum class Split { kTune, kHeldOut };
Split split_of(std::string_view name);
const char* to_string(Split split);

// The Fretting-Transformer difficulty of a (string, fret) sequence: the mean over consecutive
// notes of 0.5*|dfret| moving up the neck or 0.75*|dfret| moving down, plus 0.25*(sum of the two
// frets), plus 0.25 when the strings are the same or adjacent and 0.5 otherwise. Returns the sum
// and the number of pairs (so pieces can be pooled).
struct DifficultySum {
  double sum = 0.0;
  long pairs = 0;
  double mean() const { return pairs > 0 ? sum / static_cast<double>(pairs) : 0.0; }
};
DifficultySum fretting_difficulty(const std::vector<StringFret>& sequence);

// Counts for one method over some notes; pooled over pieces by adding.
struct Tally {
  long notes = 0;           // notes of the truth
  long matched = 0;         // of them, found in the score (same onset to 1 ms, same pitch)
  long string_ok = 0;       // matched notes on the truth's string
  long string_fret_ok = 0;  // ... on its string and fret
  long fingered = 0;        // matched notes where the truth gives a finger
  long finger_ok = 0;       // ... and the plan's finger equals it
  DifficultySum difficulty;
  long pieces = 0;

  Tally& operator+=(const Tally& o);
  double string_pct() const {
    return matched ? 100.0 * static_cast<double>(string_ok) / static_cast<double>(matched) : 0.0;
  }
  double string_fret_pct() const {
    return matched ? 100.0 * static_cast<double>(string_fret_ok) / static_cast<double>(matched) : 0.0;
  }
  double finger_pct() const {
    return fingered ? 100.0 * static_cast<double>(finger_ok) / static_cast<double>(fingered) : 0.0;
  }
};

// Scores `plan` (parallel to score.notes) against the truth.
Tally score_plan(const Score& score, const Plan& plan, const std::vector<TruthNote>& truth);
// The truth's own difficulty (and note count), for reference.
Tally score_truth(const std::vector<TruthNote>& truth);

// The kind of note lengths of each piece of a data folder, from its index.csv's `durations`
// column ("real", "gap"): name -> kind. Empty when there is no such file or column.
std::map<std::string, std::string> piece_lengths(const std::filesystem::path& dir);

struct EvalOptions {
  std::vector<Method> methods{Method::kLowest, Method::kWindow, Method::kGlobal,
                              Method::kLive};  // planners (plan_with)
  HandrixOptions handrix;
  bool include_tune = true, include_held_out = true;
};

struct PieceResult {
  std::string name;
  Split split = Split::kTune;
  std::vector<Tally> per_method;  // parallel to EvalOptions::methods
  Tally truth;
};

struct EvalResult {
  std::vector<Method> methods;
  std::vector<PieceResult> pieces;
  std::vector<std::string> warnings;  // pieces that could not be read, with the reason
  // Pooled over the pieces of one split (or both).
  std::vector<Tally> pooled(Split split) const;
  std::vector<Tally> pooled_all() const;
  Tally truth(Split split) const;
};

// The NAMEs of every NAME.mid with a NAME.truth.csv beside it, in name order. Throws InputError if
// `dir` is not a folder or holds no such pair.
std::vector<std::string> truth_pieces(const std::filesystem::path& dir);

// Every piece of truth_pieces(dir), scored.
EvalResult evaluate_folder(const std::filesystem::path& dir, const EvalOptions& options);

}  // namespace gtr::fingering
