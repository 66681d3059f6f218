#include "model/sensor_dynamics.hpp"

#include <cmath>
#include <complex>

#include <gtest/gtest.h>

namespace gyrogate::model {
namespace {

TEST(SensorDynamics, TheButterworthIsThreeDbDownAtItsCutoffAndUnitAtDc) {
  for (int order : {1, 2}) {
    const SensorDynamics d{order, 262.0, 2000.0};
    ASSERT_TRUE(d.validate().ok());
    const Biquad q = d.biquad();
    EXPECT_NEAR(std::abs(frequency_response(q, 0.0)), 1.0, 1e-12);
    EXPECT_NEAR(std::abs(frequency_response(q, 262.0 / 2000.0)), std::sqrt(0.5), 1e-9);
    EXPECT_NEAR(std::abs(frequency_response(q, 0.5)), 0.0, 1e-9);  // zeros at Nyquist
    const std::vector<double> step = step_response(q, 400);
    EXPECT_NEAR(step.back(), 1.0, 1e-9);
    const std::vector<double> impulse = impulse_response(q, 400);
    double sum = 0.0;
    for (double v : impulse) sum += v;
    EXPECT_NEAR(sum, 1.0, 1e-9);
  }
}

TEST(SensorDynamics, TheSecondOrderOvershootsAsAButterworthDoes) {
  // The analog Butterworth overshoots a step by 4.3 %; the bilinear one at 262 Hz of 2 kHz a
  // little more (the warping near Nyquist).
  const std::vector<double> step = step_response(SensorDynamics{2, 262.0, 2000.0}.biquad(), 400);
  double peak = 0.0;
  for (double v : step) peak = std::max(peak, v);
  EXPECT_GT(peak, 1.04);
  EXPECT_LT(peak, 1.08);
  // First order: no overshoot.
  const std::vector<double> first = step_response(SensorDynamics{1, 100.0, 2000.0}.biquad(), 400);
  for (double v : first) EXPECT_LE(v, 1.0 + 1e-12);
}

TEST(SensorDynamics, ValidationNamesTheField) {
  EXPECT_TRUE(SensorDynamics{}.validate().ok());
  EXPECT_EQ((SensorDynamics{3, 100.0, 2000.0}).validate().error().where, "order");
  EXPECT_EQ((SensorDynamics{2, 1000.0, 2000.0}).validate().error().where, "cutoff_hz");
  EXPECT_EQ((SensorDynamics{2, 100.0, 0.0}).validate().error().where, "sample_rate_hz");
  EXPECT_EQ((SensorDynamics{0, 100.0, 0.0}).validate().error().where, "cutoff_hz");
}

}  // namespace
}  // namespace gyrogate::model
