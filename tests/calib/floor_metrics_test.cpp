#include "calib/evaluation/floor_metrics.hpp"

#include <gtest/gtest.h>

#include <vector>

#include "calib/sim/gyro_presets.hpp"
#include "calib/sim/simulator.hpp"

namespace gyrogate::calib {
namespace {

TEST(FloorMetrics, MseOfFloorAndOutputAndTheirRatio) {
  const std::vector<double> floor = {0.1, -0.1, 0.2, -0.2};  // mean square 0.025
  const std::vector<double> ref = {1.0, 2.0, 3.0, 4.0};
  const std::vector<double> out = {1.2, 2.2, 2.8, 3.8};  // errors +-0.2: MSE 0.04
  Expected<FloorComparison> c = compare_to_floor(floor, ref, out);
  ASSERT_TRUE(c.ok()) << c.error().message();
  EXPECT_EQ(c.value().samples, 4u);
  EXPECT_DOUBLE_EQ(c.value().floor_mse_dps2, 0.025);
  EXPECT_NEAR(c.value().mse_dps2, 0.04, 1e-15);
  EXPECT_NEAR(c.value().mse_over_floor, 1.6, 1e-14);
  const bool picks[] = {true, false, true, false};
  Expected<FloorComparison> some = compare_to_floor(floor, ref, out, picks);
  ASSERT_TRUE(some.ok());
  EXPECT_EQ(some.value().samples, 2u);
  EXPECT_DOUBLE_EQ(some.value().floor_mse_dps2, 0.025);
  EXPECT_FALSE(compare_to_floor(floor, ref, std::vector<double>{1.0}).ok());
  const std::vector<double> zero(4, 0.0);
  Expected<FloorComparison> none = compare_to_floor(zero, ref, out);
  ASSERT_FALSE(none.ok());
  EXPECT_EQ(none.error().where, "floor_dps");
}

TEST(FloorMetrics, TheRawOutputOfAPerfectlyCalibratedGyroSitsAtTheFloor) {
  // A gyro whose only errors are noise terms: raw - ref is the floor, ratio 1 exactly.
  GyroErrorParams p = without_nonlinear_terms(gyro_preset("stim300").value());
  for (AxisErrorParams* a : {&p.x, &p.y, &p.z}) {
    a->bias_dps = a->scale_factor_error = a->nonlinearity_per_dps = 0.0;
    a->bias_temp_coeff_dps_per_degC = a->scale_temp_coeff_per_degC = 0.0;
  }
  p.misalignment = {};
  p.bandwidth.cutoff_hz = 0.0;
  const protocol::Recording r =
      simulate(TurntableProfile::same(RateProfile::constant(10.0)), p, 2000.0, 4000, 9).value();
  const std::vector<std::vector<double>> outputs = {r.raw_x_dps, r.raw_y_dps, r.raw_z_dps};
  Expected<std::vector<FloorComparison>> c = compare_recording_to_floor(r, outputs);
  ASSERT_TRUE(c.ok()) << c.error().message();
  ASSERT_EQ(c.value().size(), 3u);
  for (const FloorComparison& axis : c.value()) EXPECT_NEAR(axis.mse_over_floor, 1.0, 1e-9);
  protocol::Recording without = r;
  without.has_floor = false;
  EXPECT_FALSE(compare_recording_to_floor(without, outputs).ok());
}

}  // namespace
}  // namespace gyrogate::calib
