#include "model/training/elm_search.hpp"

#include <cmath>

#include <gtest/gtest.h>

#include "tests/model/test_data.hpp"

namespace gyrogate::model::training {
namespace {

// A gyro-like static error: scale factor, bias and a cubic non-linearity, plus noise.
double raw_of(double rate) { return 1.03 * rate + 0.004 * rate * rate * rate / 400.0 + 0.01; }

Dataset calibration_set(int n, double noise, std::uint64_t seed) {
  testing::Gaussian g(seed);
  Dataset d;
  d.inputs.resize(n, 1);
  d.targets.resize(n);
  for (int i = 0; i < n; ++i) {
    const double rate = g.uniform(-20.0, 20.0);
    d.inputs(i, 0) = raw_of(rate) + noise * g();
    d.targets(i) = rate;
  }
  return d;
}

TEST(ElmSearch, PaperPresetIsThePapersSettings) {
  const ElmSearchOptions p = ElmSearchOptions::paper();
  EXPECT_EQ(p.pso.swarm_size, 20);
  EXPECT_EQ(p.pso.iterations, 100);
  EXPECT_EQ(p.fitness, Fitness::kTrainingMse);
  EXPECT_EQ(p.min_hidden, 1);
  EXPECT_EQ(p.max_hidden, 20);
  EXPECT_EQ(p.min_a, 0.01);
  EXPECT_EQ(p.max_a, 10.0);
  EXPECT_EQ(p.min_b, 0.01);
  EXPECT_EQ(p.max_b, 10.0);
  EXPECT_EQ(p.min_c, -20.0);
  EXPECT_EQ(p.max_c, 20.0);
  EXPECT_EQ(p.activation, ActivationKind::kImproved);
}

TEST(ElmSearch, FindsAModelThatRemovesTheStaticError) {
  const Dataset train = calibration_set(300, 0.002, 1);
  const Dataset test = calibration_set(2000, 0.0, 2);
  ElmSearchOptions o = ElmSearchOptions::paper();
  o.pso.iterations = 30;
  auto r = search_elm(train, InputLayout{}, o);
  ASSERT_TRUE(r.ok()) << r.error().message();
  const ElmSpec& best = r.value().best;
  EXPECT_GE(best.hidden_neurons, 1);
  EXPECT_LE(best.hidden_neurons, 20);
  EXPECT_GE(best.activation.a, 0.01);
  EXPECT_LE(best.activation.c, 20.0);
  ASSERT_EQ(r.value().convergence.size(), 31u);
  EXPECT_EQ(r.value().evaluations, 20 * 31);
  const ElmModel m = train_elm(train, InputLayout{}, best).value();
  // Training-set fitness is the final model's training MSE.
  EXPECT_NEAR(error_stats(m.predict(train.inputs), train.targets).mse, r.value().best_fitness_mse,
              1e-9 * r.value().best_fitness_mse + 1e-15);
  // Uncompensated, the static error at +-20 deg/s is ~0.6 deg/s; compensated, far less.
  Eigen::VectorXd raw = test.inputs.col(0);
  EXPECT_GT(error_stats(raw, test.targets).mse, 0.05);
  EXPECT_LT(error_stats(m.predict(test.inputs), test.targets).mse, 1e-3);
}

TEST(ElmSearch, HoldoutFitnessScoresUnseenSamples) {
  const Dataset train = calibration_set(300, 0.05, 3);
  ElmSearchOptions o;
  o.pso.iterations = 15;
  ASSERT_EQ(o.fitness, Fitness::kHoldout);
  auto holdout = search_elm(train, InputLayout{}, o).value();
  o.fitness = Fitness::kTrainingMse;
  auto training = search_elm(train, InputLayout{}, o).value();
  // Scored on samples it did not fit, the best fitness cannot beat the noise floor (0.05^2),
  // while the training-set score can.
  EXPECT_GT(holdout.best_fitness_mse, training.best_fitness_mse);
}

TEST(ElmSearch, SigmoidSearchesOnlyTheNeuronCount) {
  const Dataset train = calibration_set(200, 0.01, 4);
  ElmSearchOptions o = ElmSearchOptions::paper();
  o.activation = ActivationKind::kSigmoid;
  o.pso.iterations = 10;
  const ElmSearchResult r = search_elm(train, InputLayout{}, o).value();
  EXPECT_EQ(r.best.activation.kind, ActivationKind::kSigmoid);
  EXPECT_EQ(r.best.activation.a, 1.0);
  EXPECT_EQ(r.best.activation.c, 1.0);
}

TEST(ElmSearch, SameSeedSameResult) {
  const Dataset train = calibration_set(100, 0.01, 5);
  ElmSearchOptions o = ElmSearchOptions::paper();
  o.pso.iterations = 10;
  const ElmSearchResult a = search_elm(train, InputLayout{}, o).value();
  const ElmSearchResult b = search_elm(train, InputLayout{}, o).value();
  EXPECT_EQ(a.convergence, b.convergence);
  EXPECT_EQ(a.best.activation.a, b.best.activation.a);
  EXPECT_EQ(a.best.hidden_neurons, b.best.hidden_neurons);
}

TEST(ElmSearch, RejectsBadOptions) {
  const Dataset train = calibration_set(100, 0.01, 5);
  ElmSearchOptions o;
  o.max_hidden = 0;
  EXPECT_EQ(search_elm(train, InputLayout{}, o).error().where, "hidden_neurons bounds");
  o = ElmSearchOptions{};
  o.holdout_every = 1;
  EXPECT_EQ(search_elm(train, InputLayout{}, o).error().where, "holdout_every");
  o = ElmSearchOptions{};
  EXPECT_EQ(search_elm(Dataset{}, InputLayout{}, o).error().where, "training set");
}

}  // namespace
}  // namespace gyrogate::model::training
