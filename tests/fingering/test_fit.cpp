#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "cost_model.h"
#include "gtr/fingering/fit.h"
#include "linear_model.h"
#include "shared_data.h"
#include "viterbi.h"

using namespace gtr;
using namespace gtr::fingering;

namespace {

// A piece with chords, open strings, shifts, held notes and quick runs: every feature fires.
Score busy_piece(unsigned seed, int notes = 400) {
  std::mt19937 rng(seed);
  Score s;
  double t = 0.0;
  while (static_cast<int>(s.notes.size()) < notes) {
    const int chord = static_cast<int>(rng() % 4) == 0 ? 3 : 1;
    for (int k = 0; k < chord; ++k)
      s.notes.push_back({t, 0.05 + 0.1 * static_cast<double>(rng() % 12), 40 + static_cast<int>(rng() % 40), 80});
    t += 0.05 + 0.05 * static_cast<double>(rng() % 8);
  }
  sort_notes(s);
  return s;
}

// Random weights around the defaults, signed where the model allows.
HandModel random_model(unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  HandModel h;
  for (detail::Weight& w : detail::model_weights(h)) *w.value = w.non_negative ? 2.0 * u(rng) : u(rng) - 0.5;
  return h;
}

}  // namespace

// The fit moves weights along features: that is only right if every cost the searches add is
// exactly dot(weights, features). Checked on every option (its own cost and the phrase's reach
// there) and on the transitions of the path.
TEST(LinearModel, EveryOptionAndTransitionCostIsTheDotProductOfWeightsAndFeatures) {
  const Fretboard board;
  for (unsigned seed = 1; seed <= 4; ++seed) {
    HandModel hand = random_model(seed);
    const detail::CostModel model(board, hand);
    const Score score = busy_piece(seed);
    const detail::EventTable table = detail::build_event_table(score, model, 0.025, {}, true);
    const auto weights = detail::model_weights(hand);
    const std::size_t K = detail::model_weight_count();
    ASSERT_EQ(weights.size(), K);
    auto dot = [&](const std::vector<double>& phi) {
      double v = 0.0;
      for (std::size_t k = 0; k < K; ++k) v += *weights[k].value * phi[k];
      return v;
    };
    long checked = 0, reached = 0;
    for (std::size_t e = 0; e < table.events.size(); ++e)
      for (const detail::Option& o : table.options(e)) {
        if (o.cost >= hand.large_cost / 2) continue;  // L is no weight
        std::vector<double> phi(K, 0.0);
        detail::add_option_features(model, o, phi.data());
        ASSERT_NEAR(dot(phi), o.cost, 1e-9) << "event " << e << " position " << o.c;
        std::vector<double> reach(K, 0.0);
        detail::add_event_features(table, e, o, reach.data());
        ASSERT_NEAR(dot(reach), table.reach_cost(e, o), 1e-6)
            << "event " << e << " position " << o.c;  // features are floats
        if (table.reach_cost(e, o) > 0.0) ++reached;
        ++checked;
      }
    EXPECT_GT(checked, 1000);
    EXPECT_GT(reached, checked / 10);  // the phrase reach is priced somewhere
    const auto path = detail::cheapest_path(table, model, [](std::size_t, std::size_t) { return 0.0; });
    for (std::size_t e = 1; e < path.size(); ++e) {
      const detail::Option& a = table.options(e - 1)[static_cast<std::size_t>(path[e - 1])];
      const detail::Option& b = table.options(e)[static_cast<std::size_t>(path[e])];
      const double gap = table.onset_s[e] - table.onset_s[e - 1];
      std::vector<double> phi(K, 0.0);
      detail::add_transition_features(model, a, table.rings_mask(e - 1, a), b, gap, phi.data());
      ASSERT_NEAR(dot(phi), detail::transition_cost(model, a, table.rings_mask(e - 1, a), b, gap), 1e-9)
          << "event " << e;
    }
  }
}

TEST(LinearModel, EveryWeightHasANameSetParameterTakes) {
  HandrixOptions o;
  for (const auto& [name, value] : model_parameters(o.hand)) {
    set_parameter(o, name, value + 1.0);
    bool found = false;
    for (const auto& [n2, v2] : model_parameters(o.hand))
      if (n2 == name) {
        found = true;
        EXPECT_DOUBLE_EQ(v2, value + 1.0) << name;
      }
    EXPECT_TRUE(found);
  }
}

// Pieces whose human fingering is the lowest-fret one but for a habit the defaults do not have:
// every note that could be open is played fretted on the next string (with_fingers: by the
// finger of its fret).
std::vector<FitPiece> fretted_habit_pieces(bool with_fingers = false) {
  const Fretboard board;
  std::vector<FitPiece> pieces;
  for (unsigned seed = 1; seed <= 12; ++seed) {
    FitPiece p;
    p.name = "piece" + std::to_string(seed);
    p.lengths = "gap";
    std::mt19937 rng(seed);
    double t = 0.0;
    for (int i = 0; i < 120; ++i, t += 0.3) {
      // Pitches of the first position: each on its lowest fret, but fretted rather than open.
      const int pitch = 45 + static_cast<int>(rng() % 22);
      p.score.notes.push_back({t, 0.3, pitch, 80});
      int best_s = 0, best_f = 99;
      for (int s = 1; s <= kStrings; ++s) {
        const int f = pitch - board.open_pitch(s);
        if (f >= 1 && f < best_f) best_f = f, best_s = s;
      }
      p.truth.push_back({t, pitch, best_s, best_f, with_fingers ? std::min(best_f, 4) : -1});
    }
    pieces.push_back(std::move(p));
  }
  return pieces;
}

// The fit learns the habit, and cross-validation sees it.
TEST(Fit, LearnsAHabitTheDefaultsLackAndCrossValidationSeesIt) {
  const std::vector<FitPiece> pieces = fretted_habit_pieces();
  FitOptions fo;
  fo.folds = 3;
  fo.epochs = 4;
  const FitReport r = cross_validate(pieces, HandrixOptions{}, fo);
  ASSERT_EQ(r.rows.size(), 1u);
  EXPECT_GT(r.rows[0].global_fit.string_pct(), r.rows[0].global_start.string_pct() + 10.0);
  EXPECT_GT(r.fitted.hand.open_cost, HandrixOptions{}.hand.open_cost) << "open strings learned to be avoided";
}

// Restarts average the main model's weights of fits made in other orders (the seed changes the
// order, so the single fits differ); the finger pass is fitted once, on the average.
TEST(Fit, RestartsAverageTheWeightsOfFitsInOtherOrders) {
  const std::vector<FitPiece> pieces = fretted_habit_pieces(true);
  std::vector<const FitPiece*> train;
  for (const FitPiece& p : pieces) train.push_back(&p);
  FitOptions fo;
  fo.epochs = 2;
  HandrixOptions one[2];
  for (int seed = 0; seed < 2; ++seed) {
    fo.seed = seed;
    one[seed] = fit_weights(train, HandrixOptions{}, fo);
  }
  fo.seed = 0;
  fo.restarts = 2;
  const HandrixOptions both = fit_model(train, HandrixOptions{}, fo);
  const auto a = model_parameters(one[0].hand), b = model_parameters(one[1].hand), m = model_parameters(both.hand);
  ASSERT_EQ(a.size(), m.size());
  int differ = 0;
  for (std::size_t k = 0; k < a.size(); ++k) {
    differ += a[k].second != b[k].second;
    EXPECT_NEAR(m[k].second, 0.5 * (a[k].second + b[k].second), 1e-12) << a[k].first;
  }
  EXPECT_GT(differ, 5) << "another seed, another order, other weights";
  const auto pass = fit_finger_pass(train, both, fo);
  for (std::size_t k = 0; k < finger_pass::kWeights; ++k) EXPECT_DOUBLE_EQ(both.finger_pass.weights[k], pass[k]);
  EXPECT_NE(both.finger_pass.weights, HandrixOptions{}.finger_pass.weights) << "the pass was fitted";
}
