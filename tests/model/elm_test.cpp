#include "model/elm.hpp"
#include "model/training/elm_training.hpp"

#include <cmath>
#include <cstdio>

#include <gtest/gtest.h>

#include "tests/model/test_data.hpp"

namespace gyrogate::model {
namespace {

double smooth_map(double x) { return std::sin(1.5 * x) + 0.3 * x * x; }

TEST(Elm, LearnsAKnownNonLinearMap) {
  const training::Dataset train = testing::one_input(smooth_map, 400, -2.0, 2.0, 0.0, 7);
  const training::Dataset test = testing::one_input(smooth_map, 200, -1.9, 1.9, 0.0, 8);
  training::ElmSpec spec;
  spec.hidden_neurons = 20;
  auto m = training::train_elm(train, InputLayout{}, spec);
  ASSERT_TRUE(m.ok()) << m.error().message();
  const training::ErrorStats e =
      training::error_stats(m.value().predict(test.inputs), test.targets);
  EXPECT_LT(e.mse, 1e-5);
  EXPECT_LT(e.mae, 3e-3);
  // A three-neuron net cannot: the error shows the model has to work for its fit.
  spec.hidden_neurons = 1;
  auto small = training::train_elm(train, InputLayout{}, spec);
  ASSERT_TRUE(small.ok());
  EXPECT_GT(training::error_stats(small.value().predict(test.inputs), test.targets).mse, 1e-2);
}

TEST(Elm, HiddenLayerDrawsFollowHuangsDefaults) {
  const training::Dataset train = testing::one_input(smooth_map, 50, -1.0, 1.0, 0.0, 1);
  training::ElmSpec spec;
  spec.hidden_neurons = 200;
  auto m = training::train_elm(train, InputLayout{}, spec).value();
  EXPECT_GE(m.input_weights.minCoeff(), -1.0);
  EXPECT_LE(m.input_weights.maxCoeff(), 1.0);
  EXPECT_LT(m.input_weights.minCoeff(), -0.9);
  EXPECT_GT(m.input_weights.maxCoeff(), 0.9);
  EXPECT_GE(m.hidden_biases.minCoeff(), 0.0);
  EXPECT_LE(m.hidden_biases.maxCoeff(), 1.0);
}

TEST(Elm, NeuronsAreNestedAcrossSizesAndSeedsMatter) {
  const training::Dataset train = testing::one_input(smooth_map, 50, -1.0, 1.0, 0.0, 1);
  training::ElmSpec spec;
  spec.hidden_neurons = 5;
  const ElmModel a = training::train_elm(train, InputLayout{}, spec).value();
  spec.hidden_neurons = 12;
  const ElmModel b = training::train_elm(train, InputLayout{}, spec).value();
  EXPECT_EQ(a.input_weights, b.input_weights.topRows(5));
  EXPECT_EQ(a.hidden_biases, b.hidden_biases.head(5));
  spec.seed = 2;
  const ElmModel c = training::train_elm(train, InputLayout{}, spec).value();
  EXPECT_NE(c.input_weights(0, 0), b.input_weights(0, 0));
}

TEST(Elm, NormalisationMapsTrainingRangeOntoUnitInterval) {
  training::Dataset d;
  d.inputs.resize(3, 2);
  d.inputs << -20, 5, 0, 5, 10, 5;
  d.targets.resize(3);
  d.targets << -2, 0, 6;
  const Normalisation n = training::fit_normalisation(d, false);
  EXPECT_DOUBLE_EQ(n.input_offset(0), -5.0);
  EXPECT_DOUBLE_EQ(n.input_scale(0), 15.0);
  EXPECT_DOUBLE_EQ(n.input_offset(1), 5.0);  // constant column: centred, scale 1
  EXPECT_DOUBLE_EQ(n.input_scale(1), 1.0);
  EXPECT_DOUBLE_EQ(n.target_offset, 2.0);
  EXPECT_DOUBLE_EQ(n.target_scale, 4.0);
}

TEST(Elm, MinimumNormSolutionWithCollinearNeurons) {
  // Three distinct input values (like three turntable rates) and 20 neurons: H has rank 3,
  // the fit is still exact at the three points.
  training::Dataset d;
  d.inputs.resize(30, 1);
  d.targets.resize(30);
  for (int i = 0; i < 30; ++i) {
    const double x = (i % 3 == 0) ? 0.0 : (i % 3 == 1 ? -1.0 : -20.0);
    d.inputs(i, 0) = x * 1.02 + 0.003;
    d.targets(i) = x;
  }
  training::ElmSpec spec;
  spec.hidden_neurons = 20;
  auto m = training::train_elm(d, InputLayout{}, spec);
  ASSERT_TRUE(m.ok());
  EXPECT_LT(training::error_stats(m.value().predict(d.inputs), d.targets).mse, 1e-18);
  EXPECT_TRUE(m.value().output_weights.allFinite());
}

TEST(Elm, RidgeShrinksWeightsAndKeepsTheFit) {
  const training::Dataset train = testing::one_input(smooth_map, 300, -2.0, 2.0, 0.01, 3);
  training::ElmSpec spec;
  spec.hidden_neurons = 30;
  const ElmModel plain = training::train_elm(train, InputLayout{}, spec).value();
  spec.ridge = 1e-8;
  const ElmModel ridge = training::train_elm(train, InputLayout{}, spec).value();
  const double plain_mse = training::error_stats(plain.predict(train.inputs), train.targets).mse;
  const double ridge_mse = training::error_stats(ridge.predict(train.inputs), train.targets).mse;
  EXPECT_LT(ridge.output_weights.norm(), 0.8 * plain.output_weights.norm());
  // Huang's U[-1,1] weights make nearly collinear neurons: the unregularised weights are large;
  // a small ridge tames them at little cost in fit (noise variance is 1e-4).
  EXPECT_LT(ridge_mse, 3e-4);
  EXPECT_GE(ridge_mse, plain_mse);
  std::printf("plain |beta| %g mse %g, ridge |beta| %g mse %g\n", plain.output_weights.norm(),
              plain_mse, ridge.output_weights.norm(), ridge_mse);
}

TEST(Elm, PredictOneEqualsBatchPredict) {
  const training::Dataset train = testing::one_input(smooth_map, 100, -2.0, 2.0, 0.01, 4);
  training::ElmSpec spec;
  spec.hidden_neurons = 8;
  spec.activation = Activation::improved(2.0, 0.5, 3.0);
  spec.ridge = 1e-9;
  const ElmModel m = training::train_elm(train, InputLayout{}, spec).value();
  const Eigen::VectorXd batch = m.predict(train.inputs);
  // SIMD and scalar exp() may differ by an ulp, amplified by the output weights.
  const double tolerance =
      1e-15 * (m.output_weights.lpNorm<1>() + 1.0) * m.normalisation.target_scale;
  for (int i = 0; i < 100; ++i) {
    const double x = train.inputs(i, 0);
    EXPECT_NEAR(m.predict_one(std::span<const double>(&x, 1)), batch(i), tolerance);
  }
}

TEST(Elm, ResidualModelAddsItsCorrectionToTheRawRate) {
  // A gyro with 2 % scale error, bias and noise, calibrated over -20..20 deg/s.
  training::Dataset d;
  d.inputs.resize(400, 1);
  d.targets.resize(400);
  testing::Gaussian g(5);
  for (int i = 0; i < 400; ++i) {
    const double rate = g.uniform(-20.0, 20.0);
    d.inputs(i, 0) = 1.02 * rate + 0.003 + 0.002 * g();
    d.targets(i) = rate;
  }
  training::ElmSpec spec;
  spec.hidden_neurons = 10;
  spec.residual = true;
  ElmModel m = training::train_elm(d, InputLayout{}, spec).value();
  EXPECT_TRUE(m.residual);
  // The network's target range is the correction's (about 0.8 deg/s wide), not the rate's.
  EXPECT_LT(m.normalisation.target_scale, 0.5);
  EXPECT_LT(training::error_stats(m.predict(d.inputs), d.targets).mse, 1e-5);
  const double raw = 10.0;
  EXPECT_NEAR(m.predict_one(std::span<const double>(&raw, 1)),
              m.predict(Eigen::MatrixXd::Constant(1, 1, raw))(0), 1e-12);
  // With a silent network the output is the raw rate plus the correction's offset.
  m.output_weights.setZero();
  m.output_bias = 0.0;
  EXPECT_DOUBLE_EQ(m.predict_one(std::span<const double>(&raw, 1)),
                   raw + m.normalisation.target_offset);
}

TEST(Elm, SingleSampleKernelHandlesEveryWidth) {
  // Neuron counts that are not multiples of the kernel's 8 lanes, and several inputs.
  testing::Gaussian g(9);
  for (int l : {1, 7, 8, 9, 37, 256}) {
    for (int d : {1, 5}) {
      training::Dataset data;
      data.inputs.resize(300, d);
      data.targets.resize(300);
      for (int i = 0; i < 300; ++i) {
        for (int j = 0; j < d; ++j) data.inputs(i, j) = g.uniform(-3.0, 3.0);
        data.targets(i) = std::sin(data.inputs(i, 0));
      }
      InputLayout layout;
      layout.delay_taps = d;
      training::ElmSpec spec;
      spec.hidden_neurons = l;
      spec.ridge = 1e-6;
      spec.activation = Activation::improved(3.0, 0.2, -2.0);
      const ElmModel m = training::train_elm(data, layout, spec).value();
      const Eigen::VectorXd batch = m.predict(data.inputs);
      const double tolerance =
          1e-14 * (m.output_weights.lpNorm<1>() + 1.0) * m.normalisation.target_scale;
      for (int i = 0; i < 300; i += 7) {
        const Eigen::VectorXd row = data.inputs.row(i).transpose();
        ASSERT_NEAR(m.predict_one(std::span<const double>(row.data(), row.size())), batch(i),
                    tolerance)
            << "L " << l << " d " << d;
      }
    }
  }
}

TEST(Elm, RejectsBadSpecsAndShapes) {
  const training::Dataset train = testing::one_input(smooth_map, 10, -1.0, 1.0, 0.0, 1);
  training::ElmSpec spec;
  spec.hidden_neurons = 0;
  auto r = training::train_elm(train, InputLayout{}, spec);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().where, "hidden_neurons");
  spec.hidden_neurons = 3;
  spec.ridge = -1;
  EXPECT_EQ(training::train_elm(train, InputLayout{}, spec).error().where, "ridge");
  spec.ridge = 0;
  InputLayout two_taps;
  two_taps.delay_taps = 2;
  EXPECT_EQ(training::train_elm(train, two_taps, spec).error().where, "dataset");
}

TEST(Elm, ErrorStats) {
  Eigen::VectorXd p(3), t(3);
  p << 1, 2, 3;
  t << 1, 4, 2;
  const training::ErrorStats e = training::error_stats(p, t);
  EXPECT_DOUBLE_EQ(e.mse, 5.0 / 3.0);
  EXPECT_DOUBLE_EQ(e.mae, 1.0);
}

}  // namespace
}  // namespace gyrogate::model
