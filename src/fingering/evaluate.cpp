#include "gtr/fingering/evaluate.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <map>

#include "gtr/core/error.h"
#include "gtr/fingering/lowest_fret.h"
#include "gtr/midi/smf_reader.h"

namespace gtr::fingering {

namespace {

bool parse_int(std::string_view s, int& out) {
  auto r = std::from_chars(s.data(), s.data() + s.size(), out);
  return r.ec == std::errc() && r.ptr == s.data() + s.size();
}

bool parse_double(const std::string& s, double& out) {
  if (s.empty()) return false;
  char* end = nullptr;
  out = std::strtod(s.c_str(), &end);
  return end == s.c_str() + s.size() && std::isfinite(out);
}

// One CSV line's comma-separated fields (the data's files quote nothing).
std::vector<std::string> split_commas(const std::string& line) {
  std::vector<std::string> cols;
  std::size_t start = 0;
  for (std::size_t comma; (comma = line.find(',', start)) != std::string::npos; start = comma + 1)
    cols.push_back(line.substr(start, comma - start));
  cols.push_back(line.substr(start));
  return cols;
}

}  // namespace

std::int64_t onset_key(double onset_s) { return std::llround(onset_s * 1000.0); }

std::vector<TruthNote> read_truth_csv(const std::filesystem::path& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) throw InputError(path.string() + ": cannot open");
  std::vector<TruthNote> out;
  std::string line;
  int line_no = 0;
  while (std::getline(f, line)) {
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    auto fail = [&](const std::string& why) {
      return InputError(path.string() + ":" + std::to_string(line_no) + ": " + why + ": '" + line + "'");
    };
    if (line_no == 1) {
      if (line != "onset_s,pitch,string,fret,finger")
        throw fail("expected the header onset_s,pitch,string,fret,finger");
      continue;
    }
    if (line.empty()) continue;
    const std::vector<std::string> cols = split_commas(line);
    if (cols.size() != 5) throw fail("expected 5 columns");
    TruthNote t;
    if (!parse_double(cols[0], t.onset_s) || t.onset_s < 0) throw fail("bad onset_s");
    if (!parse_int(cols[1], t.pitch) || t.pitch < 0 || t.pitch > 127) throw fail("bad pitch");
    if (!parse_int(cols[2], t.string) || t.string < 1 || t.string > kStrings) throw fail("bad string");
    if (!parse_int(cols[3], t.fret) || t.fret < 0 || t.fret > 36) throw fail("bad fret");
    if (cols[4].empty())
      t.finger = -1;
    else if (!parse_int(cols[4], t.finger) || t.finger < 0 || t.finger > 4)
      throw fail("bad finger");
    out.push_back(t);
  }
  if (line_no == 0) throw InputError(path.string() + ":1: empty file");
  return out;
}

std::uint32_t name_hash(std::string_view name) {
  std::uint32_t h = 2166136261u;
  for (char ch : name) {
    h ^= static_cast<unsigned char>(ch);
    h *= 16777619u;
  }
  return h;
}

Split split_of(std::string_view name) { return (name_hash(name) & 1u) ? Split::kHeldOut : Split::kTune; }

const char* to_string(Split split) { return split == Split::kTune ? "tune" : "held-out"; }

DifficultySum fretting_difficulty(const std::vector<StringFret>& seq) {
  DifficultySum d;
  for (std::size_t i = 1; i < seq.size(); ++i) {
    const int df = seq[i].fret - seq[i - 1].fret;
    double c = df > 0 ? 0.5 * df : 0.75 * -df;
    c += 0.25 * (seq[i].fret + seq[i - 1].fret);
    c += std::abs(seq[i].string - seq[i - 1].string) <= 1 ? 0.25 : 0.5;
    d.sum += c;
    ++d.pairs;
  }
  return d;
}

Tally& Tally::operator+=(const Tally& o) {
  notes += o.notes;
  matched += o.matched;
  string_ok += o.string_ok;
  string_fret_ok += o.string_fret_ok;
  fingered += o.fingered;
  finger_ok += o.finger_ok;
  difficulty.sum += o.difficulty.sum;
  difficulty.pairs += o.difficulty.pairs;
  pieces += o.pieces;
  return *this;
}

Tally score_plan(const Score& score, const Plan& plan, const std::vector<TruthNote>& truth) {
  Tally t;
  t.pieces = 1;
  t.notes = static_cast<long>(truth.size());
  std::map<std::pair<std::int64_t, int>, std::size_t> by_key;
  for (std::size_t i = 0; i < score.notes.size(); ++i)
    by_key.emplace(std::make_pair(onset_key(score.notes[i].onset_s), score.notes[i].pitch), i);
  for (const TruthNote& tn : truth) {
    auto it = by_key.find({onset_key(tn.onset_s), tn.pitch});
    if (it == by_key.end()) continue;
    const NoteFingering& f = plan.notes[it->second];
    ++t.matched;
    if (f.string == tn.string) ++t.string_ok;
    if (f.string == tn.string && f.fret == tn.fret) ++t.string_fret_ok;
    if (tn.finger >= 0) {
      ++t.fingered;
      if (f.finger == tn.finger) ++t.finger_ok;
    }
  }
  std::vector<StringFret> seq;
  seq.reserve(plan.notes.size());
  for (const NoteFingering& f : plan.notes) seq.push_back({f.string, f.fret});
  t.difficulty = fretting_difficulty(seq);
  return t;
}

Tally score_truth(const std::vector<TruthNote>& truth) {
  Tally t;
  t.pieces = 1;
  t.notes = t.matched = t.string_ok = t.string_fret_ok = static_cast<long>(truth.size());
  for (const TruthNote& tn : truth)
    if (tn.finger >= 0) ++t.fingered, ++t.finger_ok;
  std::vector<StringFret> seq;
  seq.reserve(truth.size());
  for (const TruthNote& tn : truth) seq.push_back({tn.string, tn.fret});
  t.difficulty = fretting_difficulty(seq);
  return t;
}

std::map<std::string, std::string> piece_lengths(const std::filesystem::path& dir) {
  std::map<std::string, std::string> out;
  std::ifstream f(dir / "index.csv", std::ios::binary);
  std::string line;
  int col = -1;
  while (std::getline(f, line)) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    const std::vector<std::string> cols = split_commas(line);
    if (col < 0) {
      col = static_cast<int>(std::find(cols.begin(), cols.end(), "durations") - cols.begin());
      continue;
    }
    if (col < static_cast<int>(cols.size())) out[cols[0]] = cols[static_cast<std::size_t>(col)];
  }
  return out;
}

std::vector<Tally> EvalResult::pooled(Split split) const {
  std::vector<Tally> out(methods.size());
  for (const PieceResult& p : pieces)
    if (p.split == split)
      for (std::size_t m = 0; m < methods.size(); ++m) out[m] += p.per_method[m];
  return out;
}

std::vector<Tally> EvalResult::pooled_all() const {
  std::vector<Tally> out(methods.size());
  for (const PieceResult& p : pieces)
    for (std::size_t m = 0; m < methods.size(); ++m) out[m] += p.per_method[m];
  return out;
}

Tally EvalResult::truth(Split split) const {
  Tally t;
  for (const PieceResult& p : pieces)
    if (p.split == split) t += p.truth;
  return t;
}

std::vector<std::string> truth_pieces(const std::filesystem::path& dir) {
  namespace fs = std::filesystem;
  if (!fs::is_directory(dir)) throw InputError(dir.string() + ": not a folder");
  std::vector<std::string> names;
  for (const auto& entry : fs::directory_iterator(dir)) {
    const fs::path p = entry.path();
    if (p.extension() != ".mid") continue;
    const std::string name = p.stem().string();
    if (fs::exists(dir / (name + ".truth.csv"))) names.push_back(name);
  }
  if (names.empty()) throw InputError(dir.string() + ": no NAME.mid with a NAME.truth.csv beside it");
  std::sort(names.begin(), names.end());
  return names;
}

EvalResult evaluate_folder(const std::filesystem::path& dir, const EvalOptions& options) {
  namespace fs = std::filesystem;
  const std::vector<std::string> names = truth_pieces(dir);
  for (const Method m : options.methods) (void)plan_with(m, Score{}, Fretboard{}, options.handrix);

  EvalResult result;
  result.methods = options.methods;
  const Fretboard board;  // the data is in standard tuning, no capo (frets count from the capo)
  for (const std::string& name : names) {
    const Split split = split_of(name);
    if ((split == Split::kTune && !options.include_tune) || (split == Split::kHeldOut && !options.include_held_out))
      continue;
    PieceResult pr;
    pr.name = name;
    pr.split = split;
    try {
      Score score = midi::read_smf_file((dir / (name + ".mid")).string());
      fit_to_range(score, board, OutOfRange::kTranspose, name);
      const auto truth = read_truth_csv(dir / (name + ".truth.csv"));
      for (const Method m : options.methods)
        pr.per_method.push_back(score_plan(score, plan_with(m, score, board, options.handrix), truth));
      pr.truth = score_truth(truth);
    } catch (const InputError& e) {
      result.warnings.push_back(name + ": skipped: " + e.what());
      continue;
    }
    result.pieces.push_back(std::move(pr));
  }
  return result;
}

}  // namespace gtr::fingering
