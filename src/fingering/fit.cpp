#include "gtr/fingering/fit.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>

#include "cost_model.h"
#include "finger_pass.h"
#include "gtr/core/error.h"
#include "gtr/fingering/lowest_fret.h"
#include "gtr/midi/smf_reader.h"
#include "linear_model.h"
#include "viterbi.h"

namespace gtr::fingering {

namespace {

using detail::CostModel;
using detail::EventTable;
using detail::Option;

// The tab's string, fret and finger per score note (string 0: the tab has no such note).
struct NoteTruth {
  std::int8_t string = 0, fret = 0, finger = -1;
};
std::vector<NoteTruth> truth_per_note(const FitPiece& p) {
  std::map<std::pair<std::int64_t, int>, const TruthNote*> by_key;
  for (const TruthNote& t : p.truth) by_key.emplace(std::make_pair(onset_key(t.onset_s), t.pitch), &t);
  std::vector<NoteTruth> out(p.score.notes.size());
  for (std::size_t i = 0; i < out.size(); ++i) {
    auto it = by_key.find({onset_key(p.score.notes[i].onset_s), p.score.notes[i].pitch});
    if (it == by_key.end()) continue;
    out[i] = {static_cast<std::int8_t>(it->second->string), static_cast<std::int8_t>(it->second->fret),
              static_cast<std::int8_t>(it->second->finger)};
  }
  return out;
}

// How option o of event `ev` stands against the tab: notes off its string (or fret), fingers off.
struct Agreement {
  int wrong_place = 0, wrong_finger = 0;
};
Agreement agreement(const Option& o, const std::vector<std::size_t>& ev, const std::vector<NoteTruth>& truth) {
  Agreement a;
  for (int k = 0; k < o.v.n; ++k) {
    const NoteTruth& t = truth[ev[static_cast<std::size_t>(k)]];
    if (t.string == 0) continue;
    if (o.v.string[static_cast<std::size_t>(k)] != t.string || o.v.fret[static_cast<std::size_t>(k)] != t.fret)
      ++a.wrong_place;
    else if (t.finger >= 0 && o.fing.finger[static_cast<std::size_t>(k)] != t.finger)
      ++a.wrong_finger;
  }
  return a;
}

void add_path_features(const CostModel& model, const EventTable& table, const std::vector<int>& path,
                       std::vector<double>& phi) {
  for (std::size_t e = 0; e < path.size(); ++e) {
    const Option& o = table.options(e)[static_cast<std::size_t>(path[e])];
    detail::add_option_features(model, o, phi.data());
    detail::add_event_features(table, e, o, phi.data());
    if (e == 0) continue;
    const Option& a = table.options(e - 1)[static_cast<std::size_t>(path[e - 1])];
    detail::add_transition_features(model, a, table.rings_mask(e - 1, a), o, table.onset_s[e] - table.onset_s[e - 1],
                                    phi.data());
  }
}

// One piece's training example: the features of the tab's cheapest path and of the search's
// loss-augmented answer under the current weights.
struct Example {
  std::vector<double> truth, predicted;
  std::size_t events = 0;
};
Example example(const FitPiece& p, const std::vector<NoteTruth>& truth, const HandrixOptions& o, const Fretboard& board,
                const FitOptions& fo) {
  const CostModel model(board, o.hand);
  const EventTable table = detail::build_event_table(p.score, model, o.chord_tolerance_s, {}, true);
  const std::size_t E = table.events.size();
  // Events where some option plays the tab's notes where the tab does (else the tab's path is free there).
  std::vector<char> constrained(E, 0);
  std::vector<std::vector<Agreement>> agree(E);
  for (std::size_t e = 0; e < E; ++e) {
    const auto& opts = table.options(e);
    agree[e].resize(opts.size());
    for (std::size_t j = 0; j < opts.size(); ++j) {
      agree[e][j] = agreement(opts[j], table.events[e], truth);
      if (agree[e][j].wrong_place == 0) constrained[e] = 1;
    }
  }
  constexpr double inf = std::numeric_limits<double>::infinity();
  const auto tab_path = detail::cheapest_path(table, model, [&](std::size_t e, std::size_t j) {
    const Agreement& a = agree[e][j];
    if (constrained[e] && a.wrong_place > 0) return inf;
    return fo.finger_price * a.wrong_finger;
  });
  const auto search = detail::cheapest_path(table, model, [&](std::size_t e, std::size_t j) {
    return -fo.margin * agree[e][j].wrong_place - fo.finger_margin * agree[e][j].wrong_finger;
  });
  Example ex;
  ex.events = E;
  ex.truth.assign(detail::model_weight_count(), 0.0);
  ex.predicted.assign(detail::model_weight_count(), 0.0);
  add_path_features(model, table, tab_path, ex.truth);
  add_path_features(model, table, search, ex.predicted);
  return ex;
}

// Adds r to the row of its kind of lengths.
void pool(std::map<std::string, FitRow>& rows, const FitRow& r) {
  FitRow& into = rows[r.lengths];
  into.lengths = r.lengths;
  into += r;
}

// The order of one training pass over n examples: by a hash of each one's name, the epoch and the
// seed (0: none), so the same data gives the same weights and another seed another order.
template <class Name>
std::vector<std::size_t> epoch_order(std::size_t n, int epoch, int seed, Name&& name) {
  const std::string salt = std::to_string(epoch) + (seed ? "@" + std::to_string(seed) : std::string());
  std::vector<std::pair<std::uint32_t, std::size_t>> keyed(n);
  for (std::size_t i = 0; i < n; ++i) keyed[i] = {name_hash(name(i) + salt), i};
  std::stable_sort(keyed.begin(), keyed.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  std::vector<std::size_t> order(n);
  for (std::size_t i = 0; i < n; ++i) order[i] = keyed[i].second;
  return order;
}

Tally score_with(const FitPiece& p, Method method, const HandrixOptions& o, const Fretboard& board) {
  return score_plan(p.score, plan_with(method, p.score, board, o), p.truth);
}

}  // namespace

std::vector<FitPiece> load_fit_pieces(const std::filesystem::path& dir) {
  namespace fs = std::filesystem;
  std::vector<FitPiece> out;
  const Fretboard board;
  auto load = [&](const fs::path& folder, const std::string& fixed_lengths) {
    const auto lengths = piece_lengths(folder);
    for (const std::string& name : truth_pieces(folder)) {
      FitPiece p;
      p.name = name;
      auto it = lengths.find(name);
      p.lengths = !fixed_lengths.empty() ? fixed_lengths : it != lengths.end() ? it->second : "gap";
      p.score = midi::read_smf_file((folder / (name + ".mid")).string());
      fit_to_range(p.score, board, OutOfRange::kTranspose, name);
      p.truth = read_truth_csv(folder / (name + ".truth.csv"));
      out.push_back(std::move(p));
    }
  };
  load(dir, "");
  if (fs::is_directory(dir / "gap")) {
    // DIR's gap-length pieces are DIR/gap's own files: kept once.
    out.erase(std::remove_if(out.begin(), out.end(), [](const FitPiece& p) { return p.lengths == "gap"; }), out.end());
    load(dir / "gap", "gap");
  }
  if (fs::is_directory(dir / "legato")) load(dir / "legato", "legato");
  return out;
}

FitRow& FitRow::operator+=(const FitRow& o) {
  lowest += o.lowest;
  window_start += o.window_start;
  global_start += o.global_start;
  window_fit += o.window_fit;
  global_fit += o.global_fit;
  return *this;
}

HandrixOptions fit_weights(const std::vector<const FitPiece*>& train, const HandrixOptions& start,
                           const FitOptions& fo) {
  HandrixOptions o = start;
  const Fretboard board;
  std::vector<detail::Weight> w = detail::model_weights(o.hand);
  const std::size_t K = w.size();
  std::vector<std::vector<NoteTruth>> truths;
  truths.reserve(train.size());
  for (const FitPiece* p : train) truths.push_back(truth_per_note(*p));
  // Each weight moves in units of its feature's size on the paths (cost per event).
  std::vector<double> scale(K, 0.0);
  {
    std::vector<double> sum(K, 0.0);
    std::size_t events = 0;
    for (std::size_t i = 0; i < train.size(); ++i) {
      const Example ex = example(*train[i], truths[i], o, board, fo);
      for (std::size_t k = 0; k < K; ++k) sum[k] += 0.5 * (std::abs(ex.truth[k]) + std::abs(ex.predicted[k]));
      events += ex.events;
    }
    // A rare feature (under one event in ten) moves as if it were that common: its few events
    // must not swing its weight far.
    for (std::size_t k = 0; k < K; ++k)
      scale[k] = sum[k] > 0.0 ? 1.0 / std::max(sum[k] / static_cast<double>(events), 0.1) : 0.0;
  }
  std::vector<double> g2(K, 1e-12), avg(K, 0.0);
  std::size_t updates = 0;
  // A fixed order, shuffled per epoch by a fixed rule: the same data gives the same weights.
  for (int epoch = 0; epoch < fo.epochs; ++epoch) {
    const auto order =
        epoch_order(train.size(), epoch, fo.seed, [&](std::size_t i) { return train[i]->name + train[i]->lengths; });
    for (std::size_t i : order) {
      const Example ex = example(*train[i], truths[i], o, board, fo);
      if (ex.events == 0) continue;
      for (std::size_t k = 0; k < K; ++k) {
        if (!w[k].fitted || scale[k] == 0.0) continue;
        const double g = (ex.truth[k] - ex.predicted[k]) / static_cast<double>(ex.events);
        if (g == 0.0) continue;
        g2[k] += g * g;
        double v = *w[k].value - fo.step * scale[k] * g / std::sqrt(g2[k]);
        if (w[k].non_negative) v = std::max(0.0, v);
        *w[k].value = v;
      }
      for (std::size_t k = 0; k < K; ++k) avg[k] += *w[k].value;
      ++updates;
    }
  }
  if (updates > 0)
    for (std::size_t k = 0; k < K; ++k) *w[k].value = avg[k] / static_cast<double>(updates);
  return o;
}

std::array<double, finger_pass::kWeights> fit_finger_pass(const std::vector<const FitPiece*>& train,
                                                          const HandrixOptions& o, const FitOptions& fo) {
  const Fretboard board;
  const CostModel model(board, o.hand);
  // The pass reads strings, frets and onsets only: each piece once (its kinds of lengths differ
  // in durations alone), the tab's strings and frets as the plan it fingers.
  struct PassExample {
    std::vector<detail::HeldShape> shapes;
    std::vector<std::array<std::int8_t, detail::kFingers>> truth;  // per shape and spot, 0 = not given
  };
  std::vector<PassExample> examples;
  std::vector<std::string> names;
  for (const FitPiece* p : train) {
    if (std::find(names.begin(), names.end(), p->name) != names.end()) continue;
    names.push_back(p->name);
    const auto truth = truth_per_note(*p);
    Plan plan;
    plan.notes.resize(p->score.notes.size());
    for (std::size_t i = 0; i < truth.size(); ++i) {
      plan.notes[i].string = std::max<int>(1, truth[i].string);
      plan.notes[i].fret = truth[i].string == 0 ? 0 : truth[i].fret;
      plan.notes[i].finger = std::max<int>(0, truth[i].finger);
    }
    PassExample ex;
    ex.shapes =
        detail::held_shapes(p->score, plan, group_events(p->score, o.chord_tolerance_s), o.finger_pass.held_shape_s);
    bool any = false;
    for (const auto& s : ex.shapes) {
      std::array<std::int8_t, detail::kFingers> t{};
      for (int k = 0; k < s.n; ++k) {
        std::array<int, 5> votes{};
        for (std::size_t i : s.notes[static_cast<std::size_t>(k)])
          if (truth[i].finger >= 1 && truth[i].finger <= 4) ++votes[static_cast<std::size_t>(truth[i].finger)];
        const auto best = std::max_element(votes.begin() + 1, votes.end());
        if (*best > 0) t[static_cast<std::size_t>(k)] = static_cast<std::int8_t>(best - votes.begin()), any = true;
      }
      ex.truth.push_back(t);
    }
    if (any) examples.push_back(std::move(ex));
  }
  FingerPassOptions po = o.finger_pass;
  po.weights.fill(0.0);  // from nothing: refitting the same data gives the same weights
  std::array<double, finger_pass::kWeights> sum{};
  std::size_t updates = 0;
  constexpr double inf = std::numeric_limits<double>::infinity();
  for (int epoch = 0; epoch < fo.epochs; ++epoch) {
    const auto order = epoch_order(examples.size(), epoch, fo.seed, [&](std::size_t i) { return names[i]; });
    for (std::size_t i : order) {
      const PassExample& ex = examples[i];
      auto wrong = [&](std::size_t si, const detail::ShapeFingers& f) {
        int n = 0;
        for (int k = 0; k < ex.shapes[si].n; ++k) {
          const int t = ex.truth[si][static_cast<std::size_t>(k)];
          n += t != 0 && t != f[static_cast<std::size_t>(k)];
        }
        return n;
      };
      std::vector<double> gold, pred;
      detail::finger_shapes(
          ex.shapes, model, po, [&](std::size_t si, const detail::ShapeFingers& f) { return wrong(si, f) ? inf : 0.0; },
          &gold);
      detail::finger_shapes(
          ex.shapes, model, po,
          [&](std::size_t si, const detail::ShapeFingers& f) { return -fo.pass_margin * wrong(si, f); }, &pred);
      for (std::size_t k = 0; k < finger_pass::kWeights; ++k) po.weights[k] -= fo.pass_step * (gold[k] - pred[k]);
      for (std::size_t k = 0; k < finger_pass::kWeights; ++k) sum[k] += po.weights[k];
      ++updates;
    }
  }
  if (updates > 0)
    for (std::size_t k = 0; k < finger_pass::kWeights; ++k) po.weights[k] = sum[k] / static_cast<double>(updates);
  return po.weights;
}

HandrixOptions fit_model(const std::vector<const FitPiece*>& train, const HandrixOptions& start, const FitOptions& fo) {
  HandrixOptions out = fit_weights(train, start, fo);
  if (fo.restarts > 1) {
    const std::vector<detail::Weight> w = detail::model_weights(out.hand);
    std::vector<double> sum(w.size());
    for (std::size_t k = 0; k < w.size(); ++k) sum[k] = *w[k].value;
    for (int r = 1; r < fo.restarts; ++r) {
      FitOptions other = fo;
      other.seed = fo.seed + r;
      HandrixOptions fitted = fit_weights(train, start, other);
      const std::vector<detail::Weight> wr = detail::model_weights(fitted.hand);
      for (std::size_t k = 0; k < w.size(); ++k) sum[k] += *wr[k].value;
    }
    for (std::size_t k = 0; k < w.size(); ++k) *w[k].value = sum[k] / fo.restarts;
  }
  // The pass fingers the strings the averaged model plays: fitted once, beside its final weights.
  out.finger_pass.weights = fit_finger_pass(train, out, fo);
  return out;
}

FitReport cross_validate(const std::vector<FitPiece>& pieces, const HandrixOptions& start, const FitOptions& fo) {
  if (fo.folds < 2) throw InputError("FitOptions::folds: at least 2");
  const Fretboard board;
  // One fold: fitted on the others, scored on its own pieces. Folds share nothing they write.
  auto run_fold = [&](int fold) {
    std::vector<const FitPiece*> train, test;
    for (const FitPiece& p : pieces)
      (static_cast<int>(name_hash(p.name) % static_cast<std::uint32_t>(fo.folds)) == fold ? test : train).push_back(&p);
    const HandrixOptions fitted = fit_model(train, start, fo);
    std::map<std::string, FitRow> rows;
    for (const FitPiece* p : test) {
      FitRow r{p->lengths,
               score_plan(p->score, plan_lowest_fret(p->score, board), p->truth),
               score_with(*p, Method::kWindow, start, board),
               score_with(*p, Method::kGlobal, start, board),
               score_with(*p, Method::kWindow, fitted, board),
               score_with(*p, Method::kGlobal, fitted, board)};
      pool(rows, r);
    }
    return rows;
  };
  std::vector<std::map<std::string, FitRow>> by_fold(static_cast<std::size_t>(fo.folds));
  run_tasks(fo.run_folds, by_fold.size(), [&](std::size_t fold) { by_fold[fold] = run_fold(static_cast<int>(fold)); });
  std::map<std::string, FitRow> rows;
  for (const auto& fold_rows : by_fold)
    for (const auto& [kind, r] : fold_rows) pool(rows, r);
  FitReport report;
  for (const char* kind : {"real", "gap", "legato"})
    if (auto it = rows.find(kind); it != rows.end()) report.rows.push_back(it->second);
  std::vector<const FitPiece*> all;
  for (const FitPiece& p : pieces) all.push_back(&p);
  report.fitted = fit_model(all, start, fo);
  return report;
}

void set_hand_set_weights(HandModel& hand) { detail::set_hand_set_weights(hand); }

std::vector<std::pair<std::string, double>> model_parameters(const HandModel& hand) {
  HandModel h = hand;
  std::vector<std::pair<std::string, double>> out;
  for (const detail::Weight& w : detail::model_weights(h)) out.emplace_back(w.name, *w.value);
  return out;
}

std::string fitted_model_header(const FitReport& report, const std::string& provenance) {
  HandModel h = report.fitted.hand;
  std::ostringstream out;
  out.precision(6);
  out << "// Generated by `guitarist eval DIR --fit --write-defaults FILE` (" << provenance << "): the\n"
      << "// fingering weights fitted to human tabs, which HandModel takes as its defaults. Do not edit by hand.\n"
      << "#pragma once\n\n#include <array>\n\nnamespace gtr::fingering::fitted {\n\n";
  const auto weights = detail::model_weights(h);
  for (std::size_t k = 0; k < weights.size(); ++k) {
    const detail::Weight& w = weights[k];
    if (w.group.empty()) {
      std::string id = w.name;
      std::replace(id.begin(), id.end(), '.', '_');
      out << "inline constexpr double " << id << " = " << *w.value << ";\n";
      continue;
    }
    if (k > 0 && weights[k - 1].group == w.group) continue;  // written with the first of its group
    std::vector<double> values;
    for (std::size_t j = k; j < weights.size() && weights[j].group == w.group; ++j) values.push_back(*weights[j].value);
    out << "inline constexpr std::array<double, " << values.size() << "> " << w.group << "{";
    for (std::size_t j = 0; j < values.size(); ++j) out << (j ? ", " : "") << values[j];
    out << "};\n";
  }
  out << "\n// The finger pass's weights (gtr/fingering/finger_pass.h gives their order).\n"
      << "inline constexpr std::array<double, " << finger_pass::kWeights << "> finger_pass{";
  for (int k = 0; k < finger_pass::kWeights; ++k)
    out << (k ? ", " : "") << report.fitted.finger_pass.weights[static_cast<std::size_t>(k)];
  out << "};\n";
  out << "\n// String agreement (%) on the held-out folds of the fit, per kind of note lengths: lowest-fret,\n"
      << "// window, global (what `guitarist eval` prints beside its own figures).\n";
  for (const char* kind : {"real", "gap", "legato"}) {
    std::array<double, 3> cv{};
    for (const FitRow& r : report.rows)
      if (r.lengths == kind) cv = {r.lowest.string_pct(), r.window_fit.string_pct(), r.global_fit.string_pct()};
    out << "inline constexpr std::array<double, 3> cv_" << kind << "{" << cv[0] << ", " << cv[1] << ", " << cv[2]
        << "};\n";
  }
  out << "// Left-hand finger agreement (%) of the window mode on the same folds: real, gap, legato"
      << (report.fitted.finger_pass.enabled ? " (with the finger pass)" : "") << ".\n";
  std::array<double, 3> fingers{};
  for (const FitRow& r : report.rows)
    fingers[r.lengths == "real" ? 0 : r.lengths == "gap" ? 1 : 2] = r.window_fit.finger_pct();
  out << "inline constexpr std::array<double, 3> cv_fingers{" << fingers[0] << ", " << fingers[1] << ", " << fingers[2]
      << "};\n";
  out << "\n}  // namespace gtr::fingering::fitted\n";
  return out.str();
}

}  // namespace gtr::fingering
