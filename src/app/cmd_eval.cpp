// `guitarist eval DIR`: every fingering method against human tabs (NAME.mid + NAME.truth.csv),
// side by side, on the TUNE and HELD-OUT parts of the documented split (gtr::fingering::split_of)
// and by kind of note lengths (DIR, DIR/gap, DIR/legato); `--fit` fits the model's weights instead.
#include <array>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <sstream>
#include <tuple>
#include <utility>

#include "commands.h"
#include "gtr/core/atomic_file.h"
#include "gtr/core/error.h"
#include "gtr/fingering/evaluate.h"
#include "gtr/fingering/fit.h"
#include "options.h"

namespace gtr::app {

namespace {

struct EvalCmdOptions {
  std::string dir;
  FingeringOptions fingering;
  std::vector<std::string> methods{"lowest", "window", "global", "live"};
  std::string split = "both";  // tune | held-out | both
  bool per_piece = false;
  std::vector<std::string> params;  // name=value
  bool fit = false;
  fingering::FitOptions fit_options;
  int jobs = 2;                // --jobs
  std::string write_defaults;  // the generated header, with --fit
};

void print_rows(std::ostream& out, const char* split, const std::vector<fingering::Method>& methods,
                const std::vector<fingering::Tally>& t, const fingering::Tally& truth) {
  char buf[200];
  for (std::size_t m = 0; m < methods.size(); ++m) {
    std::snprintf(buf, sizeof buf, "%-9s %-7s %6ld %7ld %8.2f %10.2f %8.2f %6ld %10.3f\n", split,
                  fingering::to_string(methods[m]), t[m].pieces, t[m].matched, t[m].string_pct(),
                  t[m].string_fret_pct(), t[m].finger_pct(), t[m].fingered, t[m].difficulty.mean());
    out << buf;
  }
  std::snprintf(buf, sizeof buf, "%-9s %-7s %6ld %7ld %8s %10s %8s %6ld %10.3f\n", split, "truth", truth.pieces,
                truth.notes, "", "", "", truth.fingered, truth.difficulty.mean());
  out << buf;
}

// The same methods by kind of note lengths: DIR's pieces with real lengths (index.csv), DIR/gap and
// DIR/legato where they exist; beside them the cross-validated figures the defaults were fitted
// with (fitted_model.h: held-out folds at fit time; the figures above are on pieces the fit saw).
void print_by_lengths(std::ostream& out, const std::string& dir, const fingering::EvalOptions& eo,
                      const fingering::EvalResult& main) {
  namespace fs = std::filesystem;
  struct Row {
    std::string kind;
    std::vector<fingering::Tally> t;
    std::array<double, 3> cv;
    double cv_fingers;
  };
  std::vector<Row> rows;
  const auto lengths = fingering::piece_lengths(dir);
  std::vector<fingering::Tally> real(main.methods.size());
  long real_pieces = 0;
  for (const auto& p : main.pieces) {
    auto it = lengths.find(p.name);
    if (it == lengths.end() || it->second != "real") continue;
    ++real_pieces;
    for (std::size_t m = 0; m < real.size(); ++m) real[m] += p.per_method[m];
  }
  const auto& cvf = fingering::fitted::cv_fingers;
  if (real_pieces > 0) rows.push_back({"real", real, fingering::fitted::cv_real, cvf[0]});
  for (const auto& [kind, cv, fingers] : {std::tuple{"gap", fingering::fitted::cv_gap, cvf[1]},
                                          std::tuple{"legato", fingering::fitted::cv_legato, cvf[2]}}) {
    if (!fs::is_directory(fs::path(dir) / kind)) continue;
    rows.push_back({kind, fingering::evaluate_folder(fs::path(dir) / kind, eo).pooled_all(), cv, fingers});
  }
  if (rows.empty()) return;
  out << "\nstring% and left-hand finger% by note lengths (all pieces; cv = cross-validated at fit time, `eval --fit`: "
         "lowest window global; cv-pass: the window mode's fingers with the finger pass, on by default)\n";
  out << "lengths  pieces   notes";
  for (const auto& m : main.methods) {
    char buf[32];
    std::snprintf(buf, sizeof buf, " %7s", fingering::to_string(m));
    out << buf;
  }
  out << "    cv-lowest cv-window cv-global   finger%";
  for (const auto& m : main.methods) {
    char buf[32];
    std::snprintf(buf, sizeof buf, " %7s", fingering::to_string(m));
    out << buf;
  }
  out << "   cv-pass\n";
  for (const Row& row : rows) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%-8s %6ld %7ld", row.kind.c_str(), row.t.empty() ? 0L : row.t[0].pieces,
                  row.t.empty() ? 0L : row.t[0].matched);
    out << buf;
    for (const auto& t : row.t) {
      std::snprintf(buf, sizeof buf, " %7.2f", t.string_pct());
      out << buf;
    }
    std::snprintf(buf, sizeof buf, "    %9.2f %9.2f %9.2f          ", row.cv[0], row.cv[1], row.cv[2]);
    out << buf;
    for (const auto& t : row.t) {
      std::snprintf(buf, sizeof buf, " %7.2f", t.finger_pct());
      out << buf;
    }
    std::snprintf(buf, sizeof buf, " %9.2f\n", row.cv_fingers);
    out << buf;
  }
}

// --fit: the weights fitted to the tabs, K-fold cross-validated by piece on every kind of note
// lengths DIR holds, side by side with lowest-fret and the model as it started.
void run_fit(const EvalCmdOptions& o, const fingering::HandrixOptions& start) {
  if (!o.write_defaults.empty()) check_output_path(o.write_defaults);
  const auto pieces = fingering::load_fit_pieces(o.dir);
  fingering::FitOptions fo = o.fit_options;
  fo.run_folds = gtr::on_threads(o.jobs);
  const fingering::FitReport r = fingering::cross_validate(pieces, start, fo);
  std::ostringstream out;
  char buf[200];
  std::snprintf(buf, sizeof buf,
                "fit: %zu pieces (all kinds of lengths), %d folds by piece, %d epochs; string%% on the held-out fold\n",
                pieces.size(), o.fit_options.folds, o.fit_options.epochs);
  out << buf;
  out << "lengths   notes  lowest  window  global  window-fit  global-fit  (fit - lowest)  finger% window-fit "
         "global-fit\n";
  for (const auto& row : r.rows) {
    std::snprintf(buf, sizeof buf, "%-7s %7ld %7.2f %7.2f %7.2f %11.2f %11.2f %+8.2f %+6.2f %13.2f %10.2f\n",
                  row.lengths.c_str(), row.lowest.matched, row.lowest.string_pct(), row.window_start.string_pct(),
                  row.global_start.string_pct(), row.window_fit.string_pct(), row.global_fit.string_pct(),
                  row.window_fit.string_pct() - row.lowest.string_pct(),
                  row.global_fit.string_pct() - row.lowest.string_pct(), row.window_fit.finger_pct(),
                  row.global_fit.finger_pct());
    out << buf;
  }
  out << "fitted on every piece:";
  for (const auto& [name, value] : fingering::model_parameters(r.fitted.hand)) {
    std::snprintf(buf, sizeof buf, " %s=%.4g", name.c_str(), value);
    out << buf;
  }
  out << '\n';
  std::cout << out.str() << std::flush;
  if (!o.write_defaults.empty()) {
    // The command that rewrites this header: the fit's options that are not their defaults.
    const fingering::FitOptions d;
    std::string cmd = "guitarist eval " + o.dir + " --fit";
    if (fo.restarts != d.restarts) cmd += " --restarts " + std::to_string(fo.restarts);
    if (fo.seed != d.seed) cmd += " --seed " + std::to_string(fo.seed);
    if (fo.epochs != d.epochs) cmd += " --epochs " + std::to_string(fo.epochs);
    if (fo.folds != d.folds) cmd += " --folds " + std::to_string(fo.folds);
    for (auto [flag, v, dv] : {std::tuple{" --finger-margin ", fo.finger_margin, d.finger_margin},
                               {" --finger-price ", fo.finger_price, d.finger_price},
                               {" --margin ", fo.margin, d.margin},
                               {" --step ", fo.step, d.step},
                               {" --pass-margin ", fo.pass_margin, d.pass_margin},
                               {" --pass-step ", fo.pass_step, d.pass_step}})
      if (v != dv) {
        std::snprintf(buf, sizeof buf, "%g", v);
        cmd += flag + std::string(buf);
      }
    if (start.finger_pass.enabled != fingering::FingerPassOptions{}.enabled)
      cmd += start.finger_pass.enabled ? " --param finger_pass=1" : " --param finger_pass=0";
    write_file_atomically(o.write_defaults, fingering::fitted_model_header(r, cmd));
    std::cerr << "eval: wrote " << o.write_defaults << "\n";
  }
}

void run_eval(const EvalCmdOptions& o) {
  fingering::EvalOptions eo;
  eo.methods.clear();
  for (const std::string& m : o.methods) eo.methods.push_back(parse_method(m));
  eo.handrix = make_handrix_options(o.fingering);
  if (o.fit) fingering::set_hand_set_weights(eo.handrix.hand);  // the fit starts where it always does
  for (const std::string& p : o.params) {
    const auto eq = p.find('=');
    if (eq == std::string::npos) throw InputError("--param: expected name=value, got '" + p + "'");
    try {
      fingering::set_parameter(eo.handrix, p.substr(0, eq), std::stod(p.substr(eq + 1)));
    } catch (const InputError& e) {
      throw InputError(std::string("--param: ") + e.what());
    }
  }
  if (o.fit) return run_fit(o, eo.handrix);
  eo.include_tune = o.split != "held-out";
  eo.include_held_out = o.split != "tune";
  const fingering::EvalResult r = fingering::evaluate_folder(o.dir, eo);
  print_warnings(o.dir, r.warnings);
  std::ostringstream out;
  if (o.per_piece) {
    out << "split     piece                                              notes  string% per method\n";
    for (const auto& p : r.pieces) {
      char buf[160];
      std::snprintf(buf, sizeof buf, "%-9s %-50.50s %6ld", fingering::to_string(p.split), p.name.c_str(),
                    p.per_method.empty() ? 0L : p.per_method[0].matched);
      out << buf;
      for (std::size_t m = 0; m < r.methods.size(); ++m) {
        std::snprintf(buf, sizeof buf, "  %s %6.2f", fingering::to_string(r.methods[m]), p.per_method[m].string_pct());
        out << buf;
      }
      out << '\n';
    }
    out << '\n';
  }
  out << "skill " << o.fingering.skill << ", lookahead W=" << eo.handrix.lookahead << ", hand "
      << eo.handrix.hand.hand_size_mm << " mm; split: FNV-1a(name) even = tune, odd = held-out\n";
  out << "split     method  pieces   notes  string%  str+fret%  finger%  (of n) difficulty\n";
  if (eo.include_tune)
    print_rows(out, "tune", r.methods, r.pooled(fingering::Split::kTune), r.truth(fingering::Split::kTune));
  if (eo.include_held_out)
    print_rows(out, "held-out", r.methods, r.pooled(fingering::Split::kHeldOut), r.truth(fingering::Split::kHeldOut));
  print_by_lengths(out, o.dir, eo, r);
  std::cout << out.str() << std::flush;
}

}  // namespace

void register_eval_command(CLI::App& app) {
  auto o = std::make_shared<EvalCmdOptions>();
  CLI::App* cmd = app.add_subcommand(
      "eval", "Score every fingering method against human tabs: a folder of NAME.mid + NAME.truth.csv");
  cmd->add_option("dir", o->dir, "Folder such as ../shared/data/classtab")->required()->check(CLI::ExistingDirectory);
  add_fingering_options(*cmd, o->fingering);
  cmd->add_option("--methods", o->methods, "Methods to compare (default: lowest window global live)")
      ->check(CLI::IsMember({"window", "global", "live", "lowest"}))
      ->delimiter(',');
  cmd->add_option("--split", o->split, "tune, held-out or both (default)")
      ->check(CLI::IsMember({"tune", "held-out", "both"}));
  cmd->add_option("--param", o->params, "Override a model parameter, name=value (repeatable; see handrix.h)");
  cmd->add_flag("--per-piece", o->per_piece, "Also one line per piece");
  cmd->add_flag("--fit", o->fit,
                "Fit the model's weights to the tabs (cross-validated by piece over DIR, DIR/gap, DIR/legato)");
  cmd->add_option("--folds", o->fit_options.folds, "With --fit: folds of the cross-validation (default 5)")
      ->check(CLI::Range(2, 50));
  cmd->add_option("--epochs", o->fit_options.epochs, "With --fit: passes over the training pieces (default 6)")
      ->check(CLI::Range(1, 100));
  cmd->add_option("--step", o->fit_options.step, "With --fit: the perceptron's step (default 0.05)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--pass-margin", o->fit_options.pass_margin,
                  "With --fit: the finger pass's loss augmentation per finger other than the tab's (default 6)");
  cmd->add_option("--pass-step", o->fit_options.pass_step,
                  "With --fit: the finger pass's perceptron step (default 0.1)");
  cmd->add_option("--jobs", o->jobs, "With --fit: folds fitted side by side (default 2)")->check(CLI::Range(1, 64));
  cmd->add_option("--finger-margin", o->fit_options.finger_margin,
                  "With --fit: loss augmentation per finger other than the tab's (default 1)");
  cmd->add_option(
         "--finger-price", o->fit_options.finger_price,
         "With --fit: what a finger other than the tab's costs the tab's own path, where the tab gives one (default 2)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--seed", o->fit_options.seed,
                  "With --fit: another order of the training passes (default 0, the committed one)");
  cmd->add_option("--restarts", o->fit_options.restarts,
                  "With --fit: fits with that many seeds, their weights averaged (default 1)")
      ->check(CLI::Range(1, 20));
  cmd->add_option("--margin", o->fit_options.margin,
                  "With --fit: loss augmentation per note off the tab's string (default 1)");
  cmd->add_option("--write-defaults", o->write_defaults,
                  "With --fit: write the fitted weights as a header (include/gtr/fingering/fitted_model.h)");
  cmd->callback([o] { run_eval(*o); });
}

}  // namespace gtr::app
