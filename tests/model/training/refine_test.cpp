#include "model/training/refine.hpp"

#include <cmath>
#include <cstdio>
#include <string>

#include <gtest/gtest.h>

#include "tests/model/test_data.hpp"

namespace gyrogate::model::training {
namespace {

double truth(double x) { return 0.8 * x + 0.2 * std::tanh(2.0 * x); }

ElmModel trained(const Dataset& d, int l, Activation act = Activation::improved(1.5, 0.2, 1.0)) {
  ElmSpec spec;
  spec.hidden_neurons = l;
  spec.activation = act;
  spec.ridge = 0.0;
  return train_elm(d, InputLayout{}, spec).value();
}

TEST(Refine, SquaredLossOnOutputWeightsLandsOnTheClosedForm) {
  // A well-conditioned problem (few neurons): the closed form is unique.
  const Dataset d = testing::one_input(truth, 500, -1.0, 1.0, 0.05, 11);
  ElmModel closed = trained(d, 3);
  ElmModel refined = closed;
  // Start Ceres away from the answer.
  refined.output_weights.setZero();
  refined.output_bias = 0.0;
  RefineOptions o;
  o.loss = RobustLoss::kSquared;
  auto s = refine_elm(refined, d, o);
  ASSERT_TRUE(s.ok()) << s.error().message();
  const double rel =
      (refined.output_weights - closed.output_weights).norm() / closed.output_weights.norm();
  EXPECT_LT(rel, 1e-6) << s.value().termination;
  std::printf("relative difference Ceres vs closed form: %.2e\n", rel);
  EXPECT_NEAR(refined.output_bias, closed.output_bias, 1e-6 * std::abs(closed.output_bias) + 1e-9);
  EXPECT_LT(s.value().final_cost, s.value().initial_cost);
}

TEST(Refine, RobustLossResistsGrossOutliers) {
  // Targets with 2 % spikes of 50x the noise; held-out data is clean (the true map).
  const double noise = 0.02;
  Dataset d = testing::one_input(truth, 1000, -1.0, 1.0, noise, 21);
  testing::Gaussian g(99);
  int spikes = 0;
  for (Eigen::Index i = 0; i < d.size(); ++i) {
    if (g.uniform(0.0, 1.0) < 0.02) {
      d.targets(i) += 50.0 * noise * (g.uniform(0.0, 1.0) < 0.7 ? 1.0 : -1.0);
      ++spikes;
    }
  }
  ASSERT_GT(spikes, 10);
  const Dataset clean = testing::one_input(truth, 500, -0.95, 0.95, 0.0, 22);
  ElmModel closed = trained(d, 6);
  const double closed_mse = error_stats(closed.predict(clean.inputs), clean.targets).mse;
  for (RobustLoss loss : {RobustLoss::kHuber, RobustLoss::kCauchy, RobustLoss::kSoftL1}) {
    ElmModel robust = closed;
    RefineOptions o;
    o.loss = loss;
    auto s = refine_elm(robust, d, o);
    ASSERT_TRUE(s.ok()) << s.error().message();
    const double robust_mse = error_stats(robust.predict(clean.inputs), clean.targets).mse;
    EXPECT_LT(2.0 * robust_mse, closed_mse)
        << to_string(loss) << ": " << robust_mse << " vs " << closed_mse;
    std::printf("%s: clean held-out MSE closed form %.3g, robust %.3g (%.1fx lower)\n",
                std::string(to_string(loss)).c_str(), closed_mse, robust_mse,
                closed_mse / robust_mse);
    // The scale came from the MAD of the residuals, about the noise in normalised units.
    EXPECT_GT(s.value().loss_scale, 0.0);
  }
}

TEST(Refine, JointRefinementMovesTheActivationAndLowersTheCost) {
  const Dataset d = testing::one_input(truth, 400, -1.0, 1.0, 0.01, 5);
  ElmModel m = trained(d, 4, Activation::improved(0.3, 2.0, 1.0));
  const ElmModel before = m;
  RefineOptions o;
  o.loss = RobustLoss::kSquared;
  o.refine_activation = true;
  auto s = refine_elm(m, d, o);
  ASSERT_TRUE(s.ok()) << s.error().message();
  EXPECT_NE(m.activation.a, before.activation.a);
  EXPECT_NE(m.activation.b, before.activation.b);
  EXPECT_EQ(m.activation.c, before.activation.c);
  EXPECT_LE(error_stats(m.predict(d.inputs), d.targets).mse,
            error_stats(before.predict(d.inputs), d.targets).mse);
}

TEST(Refine, RejectionsLeaveTheModelUntouched) {
  const Dataset d = testing::one_input(truth, 50, -1.0, 1.0, 0.01, 5);
  ElmModel m = trained(d, 3, Activation::sigmoid());
  const Eigen::VectorXd weights = m.output_weights;
  RefineOptions o;
  o.refine_activation = true;
  auto r = refine_elm(m, d, o);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().where, "refine_activation");
  EXPECT_EQ(m.output_weights, weights);
  o = RefineOptions{};
  o.loss_scale = -1;
  EXPECT_EQ(refine_elm(m, d, o).error().where, "loss_scale");
  Dataset empty;
  EXPECT_EQ(refine_elm(m, empty, RefineOptions{}).error().where, "training set");
}

TEST(Refine, LossNamesRoundTrip) {
  RobustLoss l{};
  for (RobustLoss x :
       {RobustLoss::kSquared, RobustLoss::kHuber, RobustLoss::kCauchy, RobustLoss::kSoftL1}) {
    ASSERT_TRUE(parse_robust_loss(to_string(x), &l));
    EXPECT_EQ(l, x);
  }
  EXPECT_FALSE(parse_robust_loss("tukey", &l));
}

}  // namespace
}  // namespace gyrogate::model::training
