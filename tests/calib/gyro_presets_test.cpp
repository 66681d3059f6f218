#include "calib/sim/gyro_presets.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "calib/sim/gyro_error_model.hpp"

namespace gyrogate::calib {
namespace {

GyroErrorParams preset(std::string_view name) {
  Expected<GyroErrorParams> params = gyro_preset(name);
  EXPECT_TRUE(params.ok()) << params.error().message();
  return params.value();
}

// The same gyro with every stochastic term off: only bias, scale, non-linearity, coupling,
// temperature.
GyroErrorParams deterministic_part(GyroErrorParams p) {
  for (AxisErrorParams* axis : {&p.x, &p.y, &p.z}) {
    axis->quantisation_deg = 0.0;
    axis->arw_dps_per_sqrt_hz = 0.0;
    axis->bias_instability_dps = 0.0;
    axis->rrw_dps_per_sqrt_s = 0.0;
    axis->rate_ramp_dps_per_s = 0.0;
  }
  return p;
}

// Error raw - true of the first sample when both axes turn at rate_dps.
GyroSample error_at(const GyroErrorParams& params, double rate_dps) {
  Expected<GyroErrorGenerator> gyro = GyroErrorGenerator::create(params, kDefaultSampleRateHz, 1);
  EXPECT_TRUE(gyro.ok());
  GyroSample s = gyro.value().next(rate_dps, rate_dps);
  s.raw_x_dps -= rate_dps;
  s.raw_y_dps -= rate_dps;
  return s;
}

TEST(GyroPresets, EveryNamedPresetExistsAndValidates) {
  ASSERT_EQ(gyro_preset_names().size(), 3u);
  for (std::string_view name : gyro_preset_names()) {
    const Expected<GyroErrorParams> params = gyro_preset(name);
    ASSERT_TRUE(params.ok()) << name;
    EXPECT_TRUE(validate(params.value()).ok()) << name;
  }
}

TEST(GyroPresets, UnknownNameListsTheKnownOnes) {
  const Expected<GyroErrorParams> params = gyro_preset("adxrs450");
  ASSERT_FALSE(params.ok());
  EXPECT_EQ(params.error().message(),
            "preset: unknown gyro preset 'adxrs450'; known: paper, stim300, mpu6000");
  EXPECT_FALSE(gyro_preset("STIM300").ok());
}

// Every off-diagonal entry of M within `bound`, none zero (a full 3x3 matrix), diagonal 0.
void expect_full_misalignment_within(const GyroErrorParams& p, double bound) {
  for (std::size_t a = 0; a < 3; ++a) {
    for (std::size_t j = 0; j < 3; ++j) {
      if (a == j) {
        EXPECT_EQ(p.misalignment[a][j], 0.0);
      } else {
        EXPECT_LE(std::abs(p.misalignment[a][j]), bound) << a << j;
        EXPECT_NE(p.misalignment[a][j], 0.0) << a << j;
      }
    }
  }
}

TEST(GyroPresets, Stim300DatasheetFigures) {
  const GyroErrorParams p = preset("stim300");
  EXPECT_TRUE(p.has_z);
  expect_full_misalignment_within(p, 1e-3);  // misalignment 1 mrad
  for (const AxisErrorParams* axis : {&p.x, &p.y, &p.z}) {
    EXPECT_NEAR(axis->arw_dps_per_sqrt_hz, 0.0025, 1e-12);     // 0.15 deg/sqrt(h)
    EXPECT_NEAR(axis->bias_instability_dps, 1.3889e-4, 1e-8);  // 0.5 deg/h
    EXPECT_LE(std::abs(axis->bias_dps), 250.0 / 3600.0);       // bias range +-250 deg/h
    EXPECT_LE(std::abs(axis->scale_factor_error), 500e-6);     // +-500 ppm
    // Non-linearity within 25 ppm of 200 deg/s from the best-fit line over +-200 deg/s.
    EXPECT_LE(std::abs(axis->nonlinearity_per_dps) * (2.0 / 3.0) * 200.0 * 200.0, 25e-6 * 200.0);
  }
}

TEST(GyroPresets, Mpu6000DatasheetFigures) {
  const GyroErrorParams p = preset("mpu6000");
  EXPECT_TRUE(p.has_z);
  expect_full_misalignment_within(p, 0.02);  // cross-axis sensitivity +-2 %
  for (const AxisErrorParams* axis : {&p.x, &p.y, &p.z}) {
    EXPECT_DOUBLE_EQ(axis->arw_dps_per_sqrt_hz, 0.005);
    EXPECT_NEAR(arw_deg_per_sqrt_h_from_dps_per_sqrt_hz(axis->arw_dps_per_sqrt_hz), 0.3, 1e-12);
    EXPECT_NEAR(deg_per_h_from_dps(axis->bias_instability_dps), 4.6, 1e-9);
    EXPECT_LE(std::abs(axis->bias_dps), 20.0);            // ZRO +-20 deg/s
    EXPECT_LE(std::abs(axis->scale_factor_error), 0.03);  // +-3 %
    EXPECT_LE(std::abs(axis->nonlinearity_per_dps) * (2.0 / 3.0) * 250.0 * 250.0, 0.002 * 250.0);
    // One LSB of 1/131 deg/s per sample at 2 kHz.
    EXPECT_NEAR(quantisation_step_deg(axis->quantisation_deg) * kDefaultSampleRateHz, 1.0 / 131.0,
                1e-15);
  }
}

TEST(GyroPresets, PaperErrorLevelsAreOfTheOrderOfTable1) {
  const GyroErrorParams p = preset("paper");
  EXPECT_FALSE(p.has_z);  // the paper's gyro has two axes
  for (const AxisErrorParams* axis : {&p.x, &p.y}) {
    // White noise of a few 1e-3 deg/s per sample at 2 kHz (improved ELM MAE ~2e-3 deg/s).
    const double white_std_dps = axis->arw_dps_per_sqrt_hz * std::sqrt(kDefaultSampleRateHz);
    EXPECT_GE(white_std_dps, 1e-3);
    EXPECT_LE(white_std_dps, 5e-3);
  }
  const GyroErrorParams deterministic = deterministic_part(p);
  const GyroSample at_0 = error_at(deterministic, 0.0);
  const GyroSample at_m1 = error_at(deterministic, -1.0);
  const GyroSample at_m20 = error_at(deterministic, -20.0);
  for (double e : {at_0.raw_x_dps, at_0.raw_y_dps}) {  // a small bias, a few 1e-3 deg/s
    EXPECT_GE(std::abs(e), 1e-3);
    EXPECT_LE(std::abs(e), 1e-2);
  }
  for (double e : {at_m1.raw_x_dps, at_m1.raw_y_dps}) {  // Kalman 1.9e-2, wavelet 3.3e-2 MAE
    EXPECT_GE(std::abs(e), 0.02);
    EXPECT_LE(std::abs(e), 0.03);
  }
  for (double e : {at_m20.raw_x_dps, at_m20.raw_y_dps}) {  // Kalman 0.95, wavelet 0.33 MAE
    EXPECT_GE(std::abs(e), 0.3);
    EXPECT_LE(std::abs(e), 1.0);
  }
  EXPECT_NEAR(at_m20.raw_x_dps, -0.7165, 1e-9);
  EXPECT_NEAR(at_m1.raw_y_dps, -0.0221, 1e-9);
  EXPECT_DOUBLE_EQ(at_0.temp_degC, 25.0);  // lab temperature
}

}  // namespace
}  // namespace gyrogate::calib
