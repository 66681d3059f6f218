#include "calib/sim/gyro_error_model.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <set>
#include <vector>

namespace gyrogate::calib {
namespace {

constexpr double kFs = 2000.0;

GyroErrorGenerator make(const GyroErrorParams& params, std::uint64_t seed, double fs = kFs) {
  Expected<GyroErrorGenerator> created = GyroErrorGenerator::create(params, fs, seed);
  EXPECT_TRUE(created.ok()) << created.error().message();
  return std::move(created).value();
}

// Every term switched on, both axes different.
GyroErrorParams all_terms() {
  GyroErrorParams p;
  p.x = AxisErrorParams{1e-7, 0.0025, 1.4e-4, 1e-4, 1e-5, 0.02, 0.001, 1e-6, 2e-5};
  p.y = AxisErrorParams{2e-7, 0.0030, 2.0e-4, 2e-4, -1e-5, -0.01, -0.002, 2e-6, 1e-5};
  p.misalignment[0][1] = 1e-3;
  p.misalignment[1][0] = -1e-3;
  p.temperature = TemperatureProfile{20.0, 30.0, 5.0};
  return p;
}

struct Stats {
  double mean;
  double stddev;
};

Stats stats(const std::vector<double>& values) {
  double sum = 0.0;
  for (double v : values) sum += v;
  const double mean = sum / static_cast<double>(values.size());
  double squares = 0.0;
  for (double v : values) squares += (v - mean) * (v - mean);
  return {mean, std::sqrt(squares / static_cast<double>(values.size() - 1))};
}

TEST(GyroUnits, DatasheetConversions) {
  EXPECT_NEAR(arw_dps_per_sqrt_hz_from_deg_per_sqrt_h(0.15), 0.0025, 1e-15);
  EXPECT_NEAR(arw_deg_per_sqrt_h_from_dps_per_sqrt_hz(0.0025), 0.15, 1e-15);
  EXPECT_NEAR(dps_from_deg_per_h(0.5), 1.389e-4, 1e-7);
  EXPECT_DOUBLE_EQ(dps_from_deg_per_h(0.5), 0.5 / 3600.0);
  EXPECT_DOUBLE_EQ(deg_per_h_from_dps(1.0 / 3600.0), 1.0);
  // 1 deg/h/sqrt(h) = (1/3600 deg/s) / (60 sqrt(s)).
  EXPECT_DOUBLE_EQ(rrw_dps_per_sqrt_s_from_deg_per_h_per_sqrt_h(216000.0), 1.0);
  EXPECT_DOUBLE_EQ(rrw_deg_per_h_per_sqrt_h_from_dps_per_sqrt_s(1.0), 216000.0);
  // 1 deg/h^2 = 1/3600^2 deg/s^2.
  EXPECT_DOUBLE_EQ(ramp_dps_per_s_from_deg_per_h2(12960000.0), 1.0);
  EXPECT_DOUBLE_EQ(ramp_deg_per_h2_from_dps_per_s(1.0), 12960000.0);
  // Rate LSB 0.01 deg/s at 100 Hz: angle step 1e-4 deg, Q = 1e-4 / sqrt(12).
  EXPECT_DOUBLE_EQ(quantisation_deg_from_rate_lsb(0.01, 100.0), 1e-4 / std::sqrt(12.0));
  EXPECT_NEAR(quantisation_step_deg(1e-4 / std::sqrt(12.0)), 1e-4, 1e-18);
}

TEST(GyroErrorGenerator, SameSeedGivesIdenticalOutputAndDifferentSeedDiffers) {
  const GyroErrorParams params = all_terms();
  GyroErrorGenerator a = make(params, 42);
  GyroErrorGenerator b = make(params, 42);
  GyroErrorGenerator c = make(params, 43);
  int differing = 0;
  for (int k = 0; k < 5000; ++k) {
    const double wx = std::sin(0.01 * k);
    const GyroSample sa = a.next(wx, -wx);
    const GyroSample sb = b.next(wx, -wx);
    const GyroSample sc = c.next(wx, -wx);
    ASSERT_EQ(std::bit_cast<std::uint64_t>(sa.raw_x_dps),
              std::bit_cast<std::uint64_t>(sb.raw_x_dps));
    ASSERT_EQ(std::bit_cast<std::uint64_t>(sa.raw_y_dps),
              std::bit_cast<std::uint64_t>(sb.raw_y_dps));
    ASSERT_EQ(sa.temp_degC, sb.temp_degC);
    if (sa.raw_x_dps != sc.raw_x_dps && sa.raw_y_dps != sc.raw_y_dps) ++differing;
  }
  EXPECT_GT(differing, 4900);
  EXPECT_EQ(a.samples_generated(), 5000u);
  EXPECT_DOUBLE_EQ(a.time_s(), 2.5);
}

TEST(GyroErrorGenerator, AxesHaveIndependentNoise) {
  GyroErrorParams params;
  params.x.arw_dps_per_sqrt_hz = 0.0025;
  params.y.arw_dps_per_sqrt_hz = 0.0025;
  GyroErrorGenerator gyro = make(params, 7);
  double sxy = 0.0, sxx = 0.0, syy = 0.0;
  for (int k = 0; k < 100000; ++k) {
    const GyroSample s = gyro.next(0.0, 0.0);
    sxy += s.raw_x_dps * s.raw_y_dps;
    sxx += s.raw_x_dps * s.raw_x_dps;
    syy += s.raw_y_dps * s.raw_y_dps;
  }
  // Correlation of independent series: standard error 1/sqrt(n) = 0.003.
  EXPECT_LT(std::abs(sxy / std::sqrt(sxx * syy)), 0.015);
}

TEST(GyroErrorGenerator, WhiteNoiseStdIsArwTimesSqrtSampleRate) {
  for (const double fs : {2000.0, 500.0}) {
    GyroErrorParams params;
    params.x.arw_dps_per_sqrt_hz = 0.0025;  // 0.15 deg/sqrt(h)
    params.y.arw_dps_per_sqrt_hz = 0.005;
    GyroErrorGenerator gyro = make(params, 1234, fs);
    std::vector<double> x, y;
    for (int k = 0; k < 200000; ++k) {
      const GyroSample s = gyro.next(0.0, 0.0);
      x.push_back(s.raw_x_dps);
      y.push_back(s.raw_y_dps);
    }
    const Stats sx = stats(x);
    const Stats sy = stats(y);
    const double expected_x = 0.0025 * std::sqrt(fs);
    const double expected_y = 0.005 * std::sqrt(fs);
    EXPECT_NEAR(sx.stddev, expected_x, 0.03 * expected_x) << "fs " << fs;
    EXPECT_NEAR(sy.stddev, expected_y, 0.03 * expected_y) << "fs " << fs;
    // Zero mean: 5 standard errors.
    EXPECT_LT(std::abs(sx.mean), 5.0 * expected_x / std::sqrt(200000.0));
    EXPECT_LT(std::abs(sy.mean), 5.0 * expected_y / std::sqrt(200000.0));
  }
}

TEST(GyroErrorGenerator, MeanEqualsTheSetBias) {
  GyroErrorParams params;
  params.x.bias_dps = 3.5e-3;
  params.y.bias_dps = -2.5e-3;
  {
    GyroErrorGenerator noiseless = make(params, 5);
    for (int k = 0; k < 10; ++k) {
      const GyroSample s = noiseless.next(0.0, 0.0);
      EXPECT_EQ(s.raw_x_dps, 3.5e-3);
      EXPECT_EQ(s.raw_y_dps, -2.5e-3);
    }
  }
  params.x.arw_dps_per_sqrt_hz = 2.4e-3 / std::sqrt(kFs);  // 2.4e-3 deg/s per sample
  params.y.arw_dps_per_sqrt_hz = 2.4e-3 / std::sqrt(kFs);
  GyroErrorGenerator gyro = make(params, 5);
  std::vector<double> x, y;
  for (int k = 0; k < 200000; ++k) {
    const GyroSample s = gyro.next(0.0, 0.0);
    x.push_back(s.raw_x_dps);
    y.push_back(s.raw_y_dps);
  }
  const double standard_error = 2.4e-3 / std::sqrt(200000.0);  // 5.4e-6
  EXPECT_NEAR(stats(x).mean, 3.5e-3, 5.0 * standard_error);
  EXPECT_NEAR(stats(y).mean, -2.5e-3, 5.0 * standard_error);
}

TEST(GyroErrorGenerator, ScaleFactorNonlinearityAndCouplingOnAConstantRate) {
  GyroErrorParams params;
  params.x.scale_factor_error = 0.025;
  params.x.nonlinearity_per_dps = -5e-4;
  params.misalignment[0][1] = 1e-3;
  params.y.scale_factor_error = -0.01;
  params.y.nonlinearity_per_dps = 2e-4;
  params.misalignment[1][0] = -2e-3;
  GyroErrorGenerator gyro = make(params, 9);
  for (int k = 0; k < 3; ++k) {
    const GyroSample s = gyro.next(-20.0, 10.0);
    // x: 1.025 * -20 - 5e-4 * 400 + 1e-3 * 10 = -20.69
    EXPECT_NEAR(s.raw_x_dps, -20.69, 1e-12);
    // y: 0.99 * 10 + 2e-4 * 100 - 2e-3 * -20 = 9.96
    EXPECT_NEAR(s.raw_y_dps, 9.96, 1e-12);
  }
}

// The full 3x3 model on known rates: sensed = (I + S + M) w, nothing else switched on.
GyroErrorParams three_axis_matrix_only() {
  GyroErrorParams params;
  params.has_z = true;
  params.x.scale_factor_error = 0.01;
  params.y.scale_factor_error = -0.02;
  params.z.scale_factor_error = 0.005;
  params.misalignment = {{{0.0, 1e-3, -2e-3}, {3e-3, 0.0, 4e-3}, {-5e-3, 6e-3, 0.0}}};
  return params;
}

TEST(GyroErrorGenerator, SensingMatrixIsIdentityPlusScalePlusMisalignment) {
  const Matrix3 a = sensing_matrix(three_axis_matrix_only());
  const Matrix3 expected = {{{1.01, 1e-3, -2e-3}, {3e-3, 0.98, 4e-3}, {-5e-3, 6e-3, 1.005}}};
  for (std::size_t i = 0; i < 3; ++i) {
    for (std::size_t j = 0; j < 3; ++j) EXPECT_DOUBLE_EQ(a[i][j], expected[i][j]) << i << j;
  }
  // A two-axis gyro senses nothing on z.
  GyroErrorParams two_axes;
  two_axes.x.scale_factor_error = 0.01;
  EXPECT_EQ(sensing_matrix(two_axes)[2][2], 0.0);
  EXPECT_DOUBLE_EQ(sensing_matrix(two_axes)[0][0], 1.01);
}

TEST(GyroErrorGenerator, ThreeByThreeMatrixAppliedToKnownRates) {
  GyroErrorGenerator gyro = make(three_axis_matrix_only(), 3);
  // w = (10, -20, 30) deg/s:
  //   x = 1.01 * 10 + 1e-3 * -20 - 2e-3 * 30     = 10.1 - 0.02 - 0.06 = 10.02
  //   y = 3e-3 * 10 + 0.98 * -20 + 4e-3 * 30     = 0.03 - 19.6 + 0.12 = -19.45
  //   z = -5e-3 * 10 + 6e-3 * -20 + 1.005 * 30   = -0.05 - 0.12 + 30.15 = 29.98
  for (int k = 0; k < 3; ++k) {
    const GyroSample s = gyro.next(10.0, -20.0, 30.0);
    EXPECT_NEAR(s.raw_x_dps, 10.02, 1e-12);
    EXPECT_NEAR(s.raw_y_dps, -19.45, 1e-12);
    EXPECT_NEAR(s.raw_z_dps, 29.98, 1e-12);
  }
  // A rate about z alone shows up in x and y through M's third column only.
  const GyroSample z_only = gyro.next(0.0, 0.0, 100.0);
  EXPECT_NEAR(z_only.raw_x_dps, -0.2, 1e-12);
  EXPECT_NEAR(z_only.raw_y_dps, 0.4, 1e-12);
  EXPECT_NEAR(z_only.raw_z_dps, 100.5, 1e-12);
}

TEST(GyroErrorGenerator, ZHasItsOwnNoiseAndLeavesXAndYUnchanged) {
  GyroErrorParams two_axes;
  two_axes.x.arw_dps_per_sqrt_hz = 0.0025;
  two_axes.y.arw_dps_per_sqrt_hz = 0.0025;
  two_axes.x.bias_instability_dps = 1e-4;
  GyroErrorParams three_axes = two_axes;
  three_axes.has_z = true;
  three_axes.z.arw_dps_per_sqrt_hz = 0.005;
  three_axes.z.bias_dps = 0.25;
  GyroErrorGenerator a = make(two_axes, 31);
  GyroErrorGenerator b = make(three_axes, 31);
  std::vector<double> z;
  double sxz = 0.0, sxx = 0.0, szz = 0.0;
  for (int k = 0; k < 100000; ++k) {
    const GyroSample sa = a.next(1.0, 2.0, 3.0);
    const GyroSample sb = b.next(1.0, 2.0, 0.0);
    ASSERT_EQ(std::bit_cast<std::uint64_t>(sa.raw_x_dps),
              std::bit_cast<std::uint64_t>(sb.raw_x_dps));
    ASSERT_EQ(std::bit_cast<std::uint64_t>(sa.raw_y_dps),
              std::bit_cast<std::uint64_t>(sb.raw_y_dps));
    EXPECT_EQ(sa.raw_z_dps, 0.0);
    z.push_back(sb.raw_z_dps);
    const double ex = sb.raw_x_dps - 1.0, ez = sb.raw_z_dps - 0.25;
    sxz += ex * ez;
    sxx += ex * ex;
    szz += ez * ez;
  }
  const double expected_std = 0.005 * std::sqrt(kFs);
  EXPECT_NEAR(stats(z).stddev, expected_std, 0.03 * expected_std);
  EXPECT_NEAR(stats(z).mean, 0.25, 5.0 * expected_std / std::sqrt(100000.0));
  EXPECT_LT(std::abs(sxz / std::sqrt(sxx * szz)), 0.015);
}

TEST(GyroErrorParamsValidation, MisalignmentRules) {
  GyroErrorParams params;
  params.misalignment[1][1] = 1e-3;
  Status status = validate(params);
  ASSERT_FALSE(status.ok());
  EXPECT_EQ(status.error().where, "misalignment[1][1]");
  EXPECT_NE(status.error().what.find("diagonal"), std::string::npos) << status.error().what;

  params = GyroErrorParams{};
  params.misalignment[0][2] = 1e-3;  // z column of a two-axis gyro
  status = validate(params);
  ASSERT_FALSE(status.ok());
  EXPECT_EQ(status.error().where, "misalignment[0][2]");
  EXPECT_NE(status.error().what.find("two-axis"), std::string::npos) << status.error().what;
  params.has_z = true;
  EXPECT_TRUE(validate(params).ok());

  params.misalignment[2][0] = std::nan("");
  EXPECT_EQ(validate(params).error().where, "misalignment[2][0]");
  params.misalignment[2][0] = 0.0;
  params.z.arw_dps_per_sqrt_hz = -1.0;
  EXPECT_EQ(validate(params).error().where, "z.arw_dps_per_sqrt_hz");
  params.has_z = false;
  params.misalignment[0][2] = 0.0;
  EXPECT_TRUE(validate(params).ok());  // z is not looked at without has_z
}

TEST(GyroErrorGenerator, TemperatureProfileAndBiasSensitivity) {
  GyroErrorParams params;
  params.temperature = TemperatureProfile{20.0, 30.0, 100.0};
  params.reference_temp_degC = 25.0;
  params.x.bias_temp_coeff_dps_per_degC = 0.01;
  params.y.bias_temp_coeff_dps_per_degC = -0.002;
  const double fs = 10.0;
  GyroErrorGenerator gyro = make(params, 3, fs);
  GyroSample first = gyro.next(0.0, 0.0);
  EXPECT_DOUBLE_EQ(first.temp_degC, 20.0);
  EXPECT_NEAR(first.raw_x_dps, 0.01 * (20.0 - 25.0), 1e-15);
  for (int k = 1; k < 1000; ++k) (void)gyro.next(0.0, 0.0);
  const GyroSample at_100_s = gyro.next(0.0, 0.0);  // sample 1000, t = 100 s = one time constant
  const double expected_degC = 30.0 - 10.0 * std::exp(-1.0);
  EXPECT_NEAR(at_100_s.temp_degC, expected_degC, 1e-12);
  EXPECT_NEAR(at_100_s.raw_x_dps, 0.01 * (expected_degC - 25.0), 1e-14);
  EXPECT_NEAR(at_100_s.raw_y_dps, -0.002 * (expected_degC - 25.0), 1e-14);
}

TEST(GyroErrorGenerator, RateRampIsDeterministicRTimesT) {
  GyroErrorParams params;
  params.x.rate_ramp_dps_per_s = 1e-3;
  params.y.rate_ramp_dps_per_s = -2e-3;
  GyroErrorGenerator gyro = make(params, 3);
  for (int k = 0; k < 4001; ++k) {
    const GyroSample s = gyro.next(0.0, 0.0);
    const double t_s = k / kFs;
    ASSERT_NEAR(s.raw_x_dps, 1e-3 * t_s, 1e-15);
    ASSERT_NEAR(s.raw_y_dps, -2e-3 * t_s, 1e-15);
  }
}

TEST(GyroErrorGenerator, RateRandomWalkVarianceGrowsAsKSquaredT) {
  GyroErrorParams params;
  params.x.rrw_dps_per_sqrt_s = 0.01;
  params.y.rrw_dps_per_sqrt_s = 0.02;
  constexpr int kRuns = 2000;
  constexpr int kLate = 1000;  // t = 0.5 s
  constexpr int kEarly = 250;  // t = 0.125 s
  std::vector<double> x_early, x_late, y_late;
  for (int run = 0; run < kRuns; ++run) {
    GyroErrorGenerator gyro = make(params, 1000 + run);
    GyroSample s = gyro.next(0.0, 0.0);
    EXPECT_EQ(s.raw_x_dps, 0.0);  // the walk starts at 0
    for (int k = 1; k <= kLate; ++k) {
      s = gyro.next(0.0, 0.0);
      if (k == kEarly) x_early.push_back(s.raw_x_dps);
    }
    x_late.push_back(s.raw_x_dps);
    y_late.push_back(s.raw_y_dps);
  }
  const auto variance = [](const std::vector<double>& v) { return std::pow(stats(v).stddev, 2); };
  const double expected_x_late = 0.01 * 0.01 * (kLate / kFs);
  const double expected_x_early = 0.01 * 0.01 * (kEarly / kFs);
  const double expected_y_late = 0.02 * 0.02 * (kLate / kFs);
  EXPECT_NEAR(variance(x_late), expected_x_late, 0.15 * expected_x_late);
  EXPECT_NEAR(variance(x_early), expected_x_early, 0.15 * expected_x_early);
  EXPECT_NEAR(variance(y_late), expected_y_late, 0.15 * expected_y_late);
}

TEST(GyroErrorGenerator, QuantisedOutputIsAMultipleOfQOverDtAndKeepsTheAngle) {
  GyroErrorParams params;
  const double q_deg = 1e-5;  // angle step
  params.x.quantisation_deg = q_deg / std::sqrt(12.0);
  params.y.quantisation_deg = 2.0 * q_deg / std::sqrt(12.0);
  params.x.arw_dps_per_sqrt_hz = 1e-3;
  GyroErrorGenerator gyro = make(params, 11);
  const double x_step_dps = q_deg * kFs;        // 0.02 deg/s
  const double y_step_dps = 2.0 * q_deg * kFs;  // 0.04 deg/s
  std::set<long long> x_levels;
  double y_angle_deg = 0.0;
  const int n = 20000;
  for (int k = 0; k < n; ++k) {
    const GyroSample s = gyro.next(3.3, -1.234);
    const double x_quanta = s.raw_x_dps / x_step_dps;
    const double y_quanta = s.raw_y_dps / y_step_dps;
    ASSERT_NEAR(x_quanta, std::round(x_quanta), 1e-9) << k;
    ASSERT_NEAR(y_quanta, std::round(y_quanta), 1e-9) << k;
    x_levels.insert(std::llround(x_quanta));
    y_angle_deg += s.raw_y_dps / kFs;
    // The quantised angle stays within half a step of the true angle.
    ASSERT_NEAR(y_angle_deg, -1.234 * (k + 1) / kFs, 0.5 * 2.0 * q_deg + 1e-9) << k;
  }
  // The noisy x axis dithers over several levels around 3.3 / 0.02 = 165 quanta.
  EXPECT_GE(x_levels.size(), 5u);
  EXPECT_TRUE(x_levels.count(165) == 1);
}

TEST(GyroErrorGenerator, TermsDrawFromSeparateStreams) {
  GyroErrorParams white_only;
  white_only.x.arw_dps_per_sqrt_hz = 0.0025;
  GyroErrorParams with_walk = white_only;
  with_walk.x.rrw_dps_per_sqrt_s = 0.01;
  with_walk.y.arw_dps_per_sqrt_hz = 0.0025;
  GyroErrorGenerator a = make(white_only, 77);
  GyroErrorGenerator b = make(with_walk, 77);
  // The first sample carries no walk yet: identical white noise on x.
  EXPECT_EQ(a.next(0.0, 0.0).raw_x_dps, b.next(0.0, 0.0).raw_x_dps);
}

TEST(BiasInstability, CorrelationTimesAreLogSpaced) {
  const std::vector<double> times = bias_instability_correlation_times_s(BiasInstabilityShape{});
  ASSERT_EQ(times.size(), 4u);
  EXPECT_NEAR(times[0], 1.0, 1e-12);
  EXPECT_NEAR(times[1], 10.0, 1e-12);
  EXPECT_NEAR(times[2], 100.0, 1e-10);
  EXPECT_NEAR(times[3], 1000.0, 1e-9);
}

TEST(BiasInstability, ProcessStdScalesTheFloorToB) {
  // For 4 equal-variance processes at 1, 10, 100, 1000 s the unit-variance Allan deviation
  // averages 0.7517 (geometric mean over 2..2000 s, computed independently), so each process
  // has std 0.6643 B / 0.7517 = 0.8837 B.
  const BiasInstabilityShape shape;
  EXPECT_NEAR(bias_instability_process_std_dps(1.0, shape), 0.8837, 0.005);
  EXPECT_DOUBLE_EQ(bias_instability_process_std_dps(2e-4, shape),
                   2e-4 * bias_instability_process_std_dps(1.0, shape));
  EXPECT_EQ(bias_instability_process_std_dps(0.0, shape), 0.0);
}

TEST(BiasInstability, ProcessesStartStationary) {
  // Bias instability only: the first sample is the sum of 4 stationary processes of std
  // sigma each, so its variance over runs is 4 sigma^2.
  GyroErrorParams params;
  params.x.bias_instability_dps = 1e-3;
  const double sigma = bias_instability_process_std_dps(1e-3, params.bias_instability);
  std::vector<double> first;
  for (int run = 0; run < 3000; ++run)
    first.push_back(make(params, 500 + run).next(0, 0).raw_x_dps);
  const double variance = std::pow(stats(first).stddev, 2);
  EXPECT_NEAR(variance, 4.0 * sigma * sigma, 0.12 * 4.0 * sigma * sigma);
}

TEST(BiasInstability, WandersSlowly) {
  // Over 1 s (2000 samples) the processes with correlation times >= 10 s barely move: the
  // sample-to-sample change is far below the level.
  GyroErrorParams params;
  params.x.bias_instability_dps = 1e-3;
  GyroErrorGenerator gyro = make(params, 21);
  double previous = gyro.next(0.0, 0.0).raw_x_dps;
  double max_step = 0.0;
  for (int k = 0; k < 2000; ++k) {
    const double value = gyro.next(0.0, 0.0).raw_x_dps;
    max_step = std::max(max_step, std::abs(value - previous));
    previous = value;
  }
  const double sigma = bias_instability_process_std_dps(1e-3, params.bias_instability);
  // One-step change of the fastest (1 s) process: sigma sqrt(2 dt / T) = 0.032 sigma rms.
  EXPECT_GT(max_step, 0.0);
  EXPECT_LT(max_step, 0.2 * sigma);
}

TEST(GyroErrorParamsValidation, NamesTheField) {
  GyroErrorParams params;
  EXPECT_TRUE(validate(params).ok());
  EXPECT_TRUE(validate(all_terms()).ok());

  params.y.arw_dps_per_sqrt_hz = -1.0;
  Status status = validate(params);
  ASSERT_FALSE(status.ok());
  EXPECT_EQ(status.error().where, "y.arw_dps_per_sqrt_hz");

  params = GyroErrorParams{};
  params.x.bias_dps = std::nan("");
  status = validate(params);
  ASSERT_FALSE(status.ok());
  EXPECT_EQ(status.error().where, "x.bias_dps");

  params = GyroErrorParams{};
  params.x.scale_factor_error = -1.0;
  ASSERT_FALSE(validate(params).ok());
  EXPECT_EQ(validate(params).error().where, "x.scale_factor_error");

  params = GyroErrorParams{};
  params.bias_instability.processes = 0;
  ASSERT_FALSE(validate(params).ok());
  EXPECT_EQ(validate(params).error().where, "bias_instability.processes");

  params = GyroErrorParams{};
  params.bias_instability.max_correlation_time_s = 0.5;
  ASSERT_FALSE(validate(params).ok());
  EXPECT_EQ(validate(params).error().where, "bias_instability.max_correlation_time_s");

  params = GyroErrorParams{};
  params.temperature.time_constant_s = 0.0;
  ASSERT_FALSE(validate(params).ok());
  EXPECT_EQ(validate(params).error().where, "temperature.time_constant_s");

  Expected<GyroErrorGenerator> bad_rate = GyroErrorGenerator::create(GyroErrorParams{}, 0.0, 1);
  ASSERT_FALSE(bad_rate.ok());
  EXPECT_EQ(bad_rate.error().where, "sample_rate_hz");
}

}  // namespace
}  // namespace gyrogate::calib

namespace gyrogate::calib {
namespace {

TEST(GyroErrorFloor, WhiteNoiseAloneIsTheFloorDrawForDraw) {
  GyroErrorParams p;
  p.x.arw_dps_per_sqrt_hz = 0.005;
  p.x.bias_dps = 0.3;  // deterministic: not in the floor
  p.x.scale_factor_error = 0.01;
  GyroErrorGenerator gyro = make(p, 42);
  // The white noise of x draws from sub-stream 0 of the seed (gyro_error_model.cpp).
  NormalSource white(derive_seed(42, 0));
  const double std_dps = 0.005 * std::sqrt(kFs);
  for (int k = 0; k < 1000; ++k) {
    const GyroSample s = gyro.next(10.0, 0.0);
    EXPECT_EQ(s.floor_x_dps, std_dps * white.normal()) << k;
    EXPECT_NEAR(s.raw_x_dps - s.floor_x_dps, 1.01 * 10.0 + 0.3, 1e-12) << k;
    EXPECT_EQ(s.floor_y_dps, 0.0);
  }
}

TEST(GyroErrorFloor, RawMinusFloorIsTheDeterministicPartWithEveryTerm) {
  GyroErrorParams p = all_terms();
  p.x.scale_temp_coeff_per_degC = 1e-4;
  GyroErrorGenerator gyro = make(p, 5);
  double floor_squares = 0.0;
  for (int k = 0; k < 4000; ++k) {
    const double t = k / kFs;
    const double wx = 30.0 * std::sin(3.0 * t), wy = -12.0;
    const GyroSample s = gyro.next(wx, wy);
    const double dT = s.temp_degC - p.reference_temp_degC;
    const AxisErrorParams& a = p.x;
    const double deterministic =
        (1.0 + a.scale_factor_error + a.scale_temp_coeff_per_degC * dT) * wx +
        a.nonlinearity_per_dps * wx * wx + 1e-3 * wy + a.bias_dps +
        a.bias_temp_coeff_dps_per_degC * dT + a.rate_ramp_dps_per_s * t;
    EXPECT_NEAR(s.raw_x_dps - s.floor_x_dps, deterministic, 1e-9) << k;
    floor_squares += s.floor_x_dps * s.floor_x_dps;
  }
  // The floor is mostly the white noise: 0.0025 sqrt(2000) = 0.112 deg/s.
  EXPECT_NEAR(std::sqrt(floor_squares / 4000.0), 0.0025 * std::sqrt(kFs), 0.01);
}

TEST(GyroErrorFloor, QuantisationErrorIsInTheFloor) {
  GyroErrorParams p;
  p.x.quantisation_deg = quantisation_deg_from_rate_lsb(0.01, kFs);
  GyroErrorGenerator gyro = make(p, 1);
  for (int k = 0; k < 500; ++k) {
    const double w = 1.2345 + 0.001 * k;
    const GyroSample s = gyro.next(w, 0.0);
    EXPECT_NEAR(s.raw_x_dps - s.floor_x_dps, w, 1e-9) << k;
    EXPECT_NEAR(std::remainder(s.raw_x_dps, 0.01), 0.0, 1e-9);
  }
}

TEST(GyroErrorTemperature, SelfHeatingAtOneTimeConstantAndTheChamberRamp) {
  const TemperatureProfile warm = TemperatureProfile::self_heating(25.0, 10.0, 600.0);
  EXPECT_DOUBLE_EQ(warm.at(0.0), 25.0);
  EXPECT_NEAR(warm.at(600.0), 35.0 - 10.0 * std::exp(-1.0), 1e-12);  // 31.32 degC
  EXPECT_NEAR(warm.at(1e6), 35.0, 1e-9);
  const TemperatureProfile ramp = TemperatureProfile::chamber_ramp(5.0, 45.0, 2.0);
  EXPECT_DOUBLE_EQ(ramp.at(0.0), 5.0);
  EXPECT_DOUBLE_EQ(ramp.at(600.0), 25.0);  // 10 min at 2 degC/min
  EXPECT_DOUBLE_EQ(ramp.at(1200.0), 45.0);
  EXPECT_DOUBLE_EQ(ramp.at(5000.0), 45.0);
  EXPECT_DOUBLE_EQ(ramp.settled_after_s(), 1200.0);
  const TemperatureProfile down = TemperatureProfile::chamber_ramp(45.0, 5.0, 4.0);
  EXPECT_DOUBLE_EQ(down.at(300.0), 25.0);
  TemperatureProfile bad = ramp;
  bad.ramp_degC_per_min = -1.0;
  ASSERT_FALSE(bad.validate().ok());
  EXPECT_EQ(bad.validate().error().where, "ramp_degC_per_min");
}

TEST(GyroErrorTemperature, ScaleFactorAndBiasFollowTheTemperature) {
  GyroErrorParams p;
  p.x.scale_temp_coeff_per_degC = 100e-6;
  p.x.bias_temp_coeff_dps_per_degC = 0.02;
  GyroErrorGenerator gyro = make(p, 1);
  // 100 deg/s at 45 degC (20 above T_ref): scale 1 + 0.002, bias 0.4 deg/s.
  const GyroSample s = gyro.next_with_temperature(100.0, 0.0, 0.0, 45.0);
  EXPECT_NEAR(s.raw_x_dps, 100.2 + 0.4, 1e-12);
  EXPECT_EQ(s.temp_degC, 45.0);
}

TEST(GyroErrorBandwidth, TheSensedRateIsFilteredAndTheNoiseIsNot) {
  GyroErrorParams p;
  p.bandwidth = SensorBandwidth{50.0, 1};
  p.y.arw_dps_per_sqrt_hz = 0.001;
  GyroErrorGenerator gyro = make(p, 3);
  LowPassFilter reference = LowPassFilter::create({50.0, 1}, kFs).value();
  NormalSource white_y(derive_seed(3, 8 + 0));
  for (int k = 0; k < 400; ++k) {
    const double w = 10.0 * std::sin(2.0 * std::numbers::pi * 10.0 * k / kFs);
    const GyroSample s = gyro.next(w, 0.0);
    EXPECT_EQ(s.raw_x_dps, reference.next(w)) << k;
    EXPECT_EQ(s.raw_y_dps, 0.001 * std::sqrt(kFs) * white_y.normal()) << k;
  }
  // At or above half the sample rate the bandwidth is left out: the output is the sensed rate.
  p.bandwidth.cutoff_hz = 1000.0;
  p.y.arw_dps_per_sqrt_hz = 0.0;
  GyroErrorGenerator wide = make(p, 3);
  EXPECT_EQ(wide.next(5.0, 0.0).raw_x_dps, 5.0);
  EXPECT_EQ(wide.next(-7.0, 0.0).raw_x_dps, -7.0);
  p.bandwidth.cutoff_hz = -1.0;
  Expected<GyroErrorGenerator> negative = GyroErrorGenerator::create(p, kFs, 1);
  ASSERT_FALSE(negative.ok());
  EXPECT_EQ(negative.error().where, "bandwidth.cutoff_hz");
}

}  // namespace
}  // namespace gyrogate::calib
