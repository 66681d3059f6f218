#include "model/training/linear_stage_fit.hpp"

#include <array>
#include <cmath>
#include <cstdio>
#include <vector>

#include <gtest/gtest.h>
#include <Eigen/Dense>

#include "tests/model/test_data.hpp"

namespace gyrogate::model::training {
namespace {

constexpr double kNoiseDps = 0.01;  // white noise of the reference-vs-model error
constexpr int kSamples = 4000;

// The truth: a three-axis MEMS-like gyro, bias quadratic in temperature around 25 degC.
LinearStage truth() {
  LinearStage s = LinearStage::identity(3);
  s.bias_degree = 2;
  s.reference_temp_degC = 25.0;
  s.bias_dps[0] = {0.5, 0.01, 2e-4, 0.0};
  s.bias_dps[1] = {-0.3, -0.02, 0.0, 0.0};
  s.bias_dps[2] = {0.1, 0.005, -1e-4, 0.0};
  s.scale_matrix = {{{1.02, 0.015, -0.004}, {-0.01, 0.97, 0.02}, {0.006, -0.012, 1.01}}};
  s.quadratic_per_dps = {1e-4, -5e-5, 2e-4};
  return s;
}

// Raw rates uniform in [-100, 100] deg/s on each axis independently (rates about each axis and
// combinations), temperature uniform in [0, 50] degC; reference = truth(raw, T) + noise.
// `outliers`: that fraction of samples gets a +2 deg/s glitch (200 sigma) on axis 0's reference.
LinearSamples synthetic(double outliers, std::uint64_t seed) {
  testing::Gaussian g(seed);
  const LinearStage t = truth();
  LinearSamples s;
  s.raw_dps.resize(kSamples, 3);
  s.temp_degC.resize(kSamples);
  s.reference_dps.resize(kSamples, 3);
  for (int r = 0; r < kSamples; ++r) {
    const double raw[3] = {g.uniform(-100, 100), g.uniform(-100, 100), g.uniform(-100, 100)};
    const double temp = g.uniform(0.0, 50.0);
    const auto w = t.evaluate(raw, temp);
    for (int i = 0; i < 3; ++i) {
      s.raw_dps(r, i) = raw[i];
      s.reference_dps(r, i) = w[i] + kNoiseDps * g();
    }
    s.temp_degC(r) = temp;
    if (g.uniform(0.0, 1.0) < outliers) s.reference_dps(r, 0) += 2.0;
  }
  return s;
}

// The stage's linear coefficients of axis i (K_i., -c_i. with c = K b, q_i), the order of the
// closed form's design matrix.
Eigen::VectorXd linear_coefficients(const LinearStage& s, int i) {
  const int n = s.axes, deg = s.bias_degree;
  Eigen::VectorXd v(n + deg + 2);
  for (int j = 0; j < n; ++j) v(j) = s.scale_matrix[i][j];
  for (int p = 0; p <= deg; ++p) {
    double c = 0.0;
    for (int j = 0; j < n; ++j) c += s.scale_matrix[i][j] * s.bias_dps[j][p];
    v(n + p) = -c;
  }
  v(n + deg + 1) = s.quadratic_per_dps[i];
  return v;
}

// Standard errors of axis i's linear coefficients under white noise of kNoiseDps:
// sqrt(diag(sigma^2 (X'X)^-1)), X the design matrix of the samples.
Eigen::VectorXd standard_errors(const LinearSamples& s, int i, int deg, double t_ref) {
  const int n = 3;
  Eigen::MatrixXd x(s.raw_dps.rows(), n + deg + 2);
  x.leftCols(n) = s.raw_dps;
  for (int p = 0; p <= deg; ++p) x.col(n + p) = (s.temp_degC.array() - t_ref).pow(p);
  x.col(n + deg + 1) = s.raw_dps.col(i).array().square();
  const Eigen::MatrixXd cov = (x.transpose() * x).inverse() * kNoiseDps * kNoiseDps;
  return cov.diagonal().cwiseSqrt();
}

// The largest |fitted - truth| / standard error over every linear coefficient of every axis.
double worst_z(const LinearStage& fitted, const LinearSamples& s) {
  double worst = 0.0;
  for (int i = 0; i < 3; ++i) {
    const Eigen::VectorXd d = linear_coefficients(fitted, i) - linear_coefficients(truth(), i);
    const Eigen::VectorXd se = standard_errors(s, i, 2, 25.0);
    worst = std::max(worst, (d.array().abs() / se.array()).maxCoeff());
  }
  return worst;
}

LinearFitOptions options(RobustLoss loss) {
  LinearFitOptions o;
  o.bias_degree = 2;
  o.reference_temp_degC = 25.0;
  o.loss = loss;
  return o;
}

TEST(LinearStageFit, RecoversTheTruthWithinFiveStandardErrors) {
  const LinearSamples s = synthetic(0.0, 11);
  for (RobustLoss loss : {RobustLoss::kSquared, RobustLoss::kHuber}) {
    const auto fit = fit_linear_stage(s, options(loss));
    ASSERT_TRUE(fit.ok()) << fit.error().message();
    EXPECT_LT(worst_z(fit.value().stage, s), 5.0) << to_string(loss);
    // In physical terms too: scale within 1e-5, bias at 25 degC within 1e-3 deg/s.
    const LinearStage& f = fit.value().stage;
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j)
        EXPECT_NEAR(f.scale_matrix[i][j], truth().scale_matrix[i][j], 1e-5);
      EXPECT_NEAR(f.bias_at(i, 25.0), truth().bias_at(i, 25.0), 1e-3);
    }
  }
}

// K(T) on a gyro in the simulator's convention (calib/sim/gyro_error_model.hpp): raw_a = (1 + s_a +
// d_a (T - T_ref)) w_a + sum_j M[a][j] w_j + b_a + c_a (T - T_ref), at three temperatures
// (T_ref - 20, T_ref, T_ref + 20 degC), rates about each axis alone and together. The fitted
// slope is g_a = -d_a / (1 + s_a)^2 (first order) within 2e-6 / degC (2 % of mpu6000's
// 100 ppm/degC; the standard error is about 2e-7), and the stage with it leaves the noise.
TEST(LinearStageFit, RecoversTheScaleTemperatureCoefficientFromThreeTemperatures) {
  testing::Gaussian g(21);
  const double s[3] = {0.01, -0.008, 0.012}, d[3] = {1e-4, -6e-5, 8e-5};
  const double m[3][3] = {{0.0, 0.005, -0.003}, {0.004, 0.0, 0.002}, {-0.002, 0.006, 0.0}};
  const double b[3] = {0.8, -0.5, 0.3}, c[3] = {0.02, -0.01, 0.015};
  LinearSamples data;
  data.raw_dps.resize(kSamples, 3);
  data.temp_degC.resize(kSamples);
  data.reference_dps.resize(kSamples, 3);
  for (int r = 0; r < kSamples; ++r) {
    const double temp = 25.0 + 20.0 * static_cast<double>(r % 3 - 1);
    const double dt = temp - 25.0;
    double w[3] = {0.0, 0.0, 0.0};
    if (r % 4 == 3) {
      for (double& v : w) v = g.uniform(-160, 160);
    } else {
      w[(r / 3) % 3] = g.uniform(-160, 160);  // one axis alone
    }
    for (int a = 0; a < 3; ++a) {
      double raw = (1.0 + s[a] + d[a] * dt) * w[a] + b[a] + c[a] * dt + kNoiseDps * g();
      for (int j = 0; j < 3; ++j) raw += m[a][j] * w[j];
      data.raw_dps(r, a) = raw;
      data.reference_dps(r, a) = w[a];
    }
    data.temp_degC(r) = temp;
  }
  LinearFitOptions o;
  o.bias_degree = 1;
  o.reference_temp_degC = 25.0;
  o.quadratic = false;
  o.loss = RobustLoss::kSquared;
  const auto without = fit_linear_stage(data, o);
  o.scale_temperature = true;
  const auto with = fit_linear_stage(data, o);
  ASSERT_TRUE(with.ok()) << with.error().message();
  ASSERT_TRUE(without.ok()) << without.error().message();
  EXPECT_EQ(without.value().stage.scale_temp_per_degC, (std::array<double, 3>{0.0, 0.0, 0.0}));
  for (int a = 0; a < 3; ++a) {
    const double expected = -d[a] / ((1.0 + s[a]) * (1.0 + s[a]));
    std::printf("axis %d: g %.4e /degC, expected %.4e\n", a,
                with.value().stage.scale_temp_per_degC[a], expected);
    EXPECT_NEAR(with.value().stage.scale_temp_per_degC[a], expected, 2e-6) << a;
  }
  // The error left over the data: the noise with K(T) (0.01 deg/s), several times more without
  // (d 20 degC 160 deg/s = 0.32 deg/s at the extremes).
  const auto rms = [&data](const LinearStage& st) {
    double sq = 0.0;
    for (int r = 0; r < kSamples; ++r) {
      const double raw[3] = {data.raw_dps(r, 0), data.raw_dps(r, 1), data.raw_dps(r, 2)};
      const auto out = st.evaluate(raw, data.temp_degC(r));
      for (int a = 0; a < 3; ++a) sq += std::pow(out[a] - data.reference_dps(r, a), 2);
    }
    return std::sqrt(sq / (3.0 * kSamples));
  };
  const double rms_with = rms(with.value().stage), rms_without = rms(without.value().stage);
  std::printf("rms error: %.4g deg/s with K(T), %.4g without\n", rms_with, rms_without);
  EXPECT_LT(rms_with, 1.2 * kNoiseDps);
  EXPECT_GT(rms_without, 5.0 * kNoiseDps);
  // One temperature cannot determine it: refused, naming the data.
  LinearSamples one = data;
  one.temp_degC.setConstant(25.0);
  o.bias_degree = 0;
  const auto refused = fit_linear_stage(one, o);
  ASSERT_FALSE(refused.ok());
  EXPECT_EQ(refused.error().where, "samples");
  // Without scale there is no slope to fit.
  o.scale = false;
  EXPECT_EQ(fit_linear_stage(data, o).error().where, "scale_temperature");
}

TEST(LinearStageFit, SquaredLossLandsOnTheClosedForm) {
  const LinearSamples s = synthetic(0.0, 12);
  const auto fit = fit_linear_stage(s, options(RobustLoss::kSquared));
  ASSERT_TRUE(fit.ok()) << fit.error().message();
  for (int i = 0; i < 3; ++i) {
    const Eigen::VectorXd a = linear_coefficients(fit.value().stage, i);
    const Eigen::VectorXd b = linear_coefficients(fit.value().closed_form, i);
    EXPECT_LT((a - b).cwiseAbs().maxCoeff(), 1e-9);
  }
}

TEST(LinearStageFit, RobustLossResistsOnePercentOutliers) {
  const LinearSamples s = synthetic(0.01, 13);
  const auto squared = fit_linear_stage(s, options(RobustLoss::kSquared));
  ASSERT_TRUE(squared.ok());
  // Least squares is pulled by the glitches: axis 0's bias by about 1 % of 2 deg/s.
  EXPECT_GT(worst_z(squared.value().stage, s), 50.0);
  EXPECT_GT(std::abs(squared.value().stage.bias_at(0, 25.0) - truth().bias_at(0, 25.0)), 0.01);
  for (RobustLoss loss : {RobustLoss::kHuber, RobustLoss::kCauchy, RobustLoss::kSoftL1}) {
    const auto fit = fit_linear_stage(s, options(loss));
    ASSERT_TRUE(fit.ok()) << fit.error().message();
    // Huber's bounded influence leaves a shift of about 1 % x 1.345 sigma (~1 standard error).
    EXPECT_LT(worst_z(fit.value().stage, s), 6.0) << to_string(loss);
  }
}

TEST(LinearStageFit, RejectsDataThatCannotDetermineTheStage) {
  LinearSamples s = synthetic(0.0, 14);
  s.raw_dps.col(1).setConstant(3.0);  // axis 1 never turns
  auto fit = fit_linear_stage(s, options(RobustLoss::kHuber));
  ASSERT_FALSE(fit.ok());
  EXPECT_EQ(fit.error().where, "samples");

  s = synthetic(0.0, 14);
  s.temp_degC.setConstant(25.0);  // one temperature, degree 2
  fit = fit_linear_stage(s, options(RobustLoss::kHuber));
  ASSERT_FALSE(fit.ok());
  EXPECT_NE(fit.error().what.find("temperatures"), std::string::npos);

  LinearFitOptions o = options(RobustLoss::kHuber);
  o.bias_degree = 4;
  EXPECT_EQ(fit_linear_stage(synthetic(0.0, 14), o).error().where, "bias_degree");
}

// The acceleration sensitivity H (model/linear_stage.hpp): a gyro tilted about two axes at
// rest and turning level, with a bias of G f (f the specific force, 0.08 deg/s/g on the
// diagonal as the MPU-6000's datasheet quotes, smaller off it). The fit recovers H = -K G within
// 3e-3 deg/s/g (the noise 0.01 deg/s over 4000 rows spanning 1 g gives a standard error of a
// few 1e-4), f0 is the median attitude (level: 0, 0, 1 g), and the stage with H applied leaves
// the noise where the one without it keeps G (f - f0).
TEST(LinearStageFit, RecoversTheAccelerationSensitivityFromATiltTable) {
  testing::Gaussian g(31);
  const double kG[3][3] = {{0.08, -0.03, 0.02}, {0.01, 0.07, -0.04}, {-0.02, 0.015, 0.09}};
  LinearSamples s;
  s.raw_dps.resize(kSamples, 3);
  s.temp_degC = Eigen::VectorXd::Constant(kSamples, 25.0);
  s.reference_dps.resize(kSamples, 3);
  s.acc_g.resize(kSamples, 3);
  for (int r = 0; r < kSamples; ++r) {
    // Half the rows tilted (roll and pitch up to 80 deg) at rest, the others level, turning.
    const bool tilted = r % 2 == 0;
    const double roll = tilted ? g.uniform(-1.4, 1.4) : 0.0;
    const double pitch = tilted ? g.uniform(-1.4, 1.4) : 0.0;
    const double f[3] = {-std::sin(pitch), std::sin(roll) * std::cos(pitch),
                         std::cos(roll) * std::cos(pitch)};
    for (int i = 0; i < 3; ++i) {
      const double w = tilted ? 0.0 : g.uniform(-100.0, 100.0);
      s.reference_dps(r, i) = w;
      double bias = 0.2 * (i + 1);
      for (int j = 0; j < 3; ++j) bias += kG[i][j] * f[j];
      s.raw_dps(r, i) = 1.01 * w + bias + kNoiseDps * g();
      s.acc_g(r, i) = f[i];
    }
  }
  LinearFitOptions o;
  o.quadratic = false;
  o.acceleration = {true, true, true};
  const auto fit = fit_linear_stage(s, o);
  ASSERT_TRUE(fit.ok()) << fit.error().message();
  const LinearStage& st = fit.value().stage;
  ASSERT_TRUE(st.uses_acceleration());
  EXPECT_EQ(st.acc_reference_g, (std::array<double, 3>{0.0, 0.0, 1.0}));
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      EXPECT_NEAR(st.acc_sensitivity_dps_per_g[i][j], -kG[i][j] / 1.01, 3e-3) << i << "," << j;
    }
  }
  // Tilted 60 deg in roll at rest: only the stage with H's term comes back to 0 (within the
  // errors of H and of the bias, a few 1e-3 deg/s).
  const double f[3] = {0.0, std::sin(1.05), std::cos(1.05)};
  std::array<double, 3> raw{};
  for (int i = 0; i < 3; ++i) {
    raw[i] = 0.2 * (i + 1);
    for (int j = 0; j < 3; ++j) raw[i] += kG[i][j] * f[j];
  }
  std::array<double, 3> with = st.evaluate(raw, 25.0);
  const std::array<double, 3> without = with;
  st.add_acceleration(std::array<double, 3>{f[0], f[1], f[2]}, with);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(with[i], 0.0, 5e-3) << i;
  EXPECT_GT(std::abs(without[1]), 0.03);  // y: 0.07 sin 60 deg - 0.04 (cos 60 deg - 1)

  // Asking for H without accelerations is an error that names them.
  LinearSamples none = s;
  none.acc_g.resize(0, 3);
  EXPECT_EQ(fit_linear_stage(none, o).error().where, "samples.acc_g");
}

}  // namespace
}  // namespace gyrogate::model::training
