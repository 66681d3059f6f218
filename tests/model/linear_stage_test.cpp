#include "model/linear_stage.hpp"

#include <cmath>
#include <limits>

#include <gtest/gtest.h>

namespace gyrogate::model {
namespace {

LinearStage three_axis() {
  LinearStage s = LinearStage::identity(3);
  s.bias_degree = 2;
  s.reference_temp_degC = 20.0;
  s.bias_dps[0] = {0.5, 0.01, 0.001, 0.0};
  s.bias_dps[1] = {-0.25, 0.0, 0.0, 0.0};
  s.bias_dps[2] = {0.125, -0.02, 0.0, 0.0};
  s.scale_matrix = {{{1.02, 0.01, 0.0}, {-0.02, 0.98, 0.005}, {0.0, 0.0, 1.0}}};
  s.quadratic_per_dps = {1e-4, 0.0, -2e-4};
  return s;
}

TEST(LinearStage, IdentityReturnsTheRawRates) {
  const LinearStage s = LinearStage::identity(2);
  ASSERT_TRUE(s.validate().ok());
  const double raw[3] = {-20.5, 3.25, 0.0};
  const auto out = s.evaluate(raw, 40.0);
  EXPECT_EQ(out[0], -20.5);
  EXPECT_EQ(out[1], 3.25);
  EXPECT_EQ(out[2], 0.0);
}

TEST(LinearStage, EvaluatesTheDocumentedEquation) {
  const LinearStage s = three_axis();
  ASSERT_TRUE(s.validate().ok());
  const double raw[3] = {10.0, -5.0, 2.0};
  const double t = 30.0;  // dT = 10
  const double b0 = 0.5 + 0.1 + 0.1, b1 = -0.25, b2 = 0.125 - 0.2;
  EXPECT_DOUBLE_EQ(s.bias_at(0, t), b0);
  EXPECT_DOUBLE_EQ(s.bias_at(2, t), b2);
  const auto out = s.evaluate(raw, t);
  EXPECT_NEAR(out[0], 1.02 * (10.0 - b0) + 0.01 * (-5.0 - b1) + 1e-4 * 100.0, 1e-12);
  EXPECT_NEAR(out[1], -0.02 * (10.0 - b0) + 0.98 * (-5.0 - b1) + 0.005 * (2.0 - b2), 1e-12);
  EXPECT_NEAR(out[2], 1.0 * (2.0 - b2) - 2e-4 * 4.0, 1e-12);
}

// K(T): g_i (T - T_ref) raw_i on top; at T_ref, or with g = 0, the stage without it.
TEST(LinearStage, ScaleTemperatureSlopeAddsOnTheRawRate) {
  LinearStage s = three_axis();
  const double raw[3] = {10.0, -5.0, 2.0};
  const auto without = s.evaluate(raw, 30.0);
  s.scale_temp_per_degC = {-1e-4, 2e-4, 0.0};
  ASSERT_TRUE(s.validate().ok());
  const auto with = s.evaluate(raw, 30.0);  // dT = 10
  EXPECT_EQ(with[0], without[0] + -1e-4 * 10.0 * 10.0);
  EXPECT_EQ(with[1], without[1] + 2e-4 * 10.0 * -5.0);
  EXPECT_EQ(with[2], without[2]);
  EXPECT_EQ(s.evaluate(raw, 20.0)[0], three_axis().evaluate(raw, 20.0)[0]);  // at T_ref
  s.scale_temp_per_degC = {0.0, 0.0, 0.0};
  EXPECT_EQ(s.evaluate(raw, 30.0), without);  // bit for bit
  LinearStage two = LinearStage::identity(2);
  two.scale_temp_per_degC[2] = 1e-5;
  ASSERT_FALSE(two.validate().ok());
  EXPECT_EQ(two.validate().error().where, "scale_temp_per_degC[2]");
  two.scale_temp_per_degC = {std::numeric_limits<double>::infinity(), 0.0, 0.0};
  EXPECT_EQ(two.validate().error().where, "scale_temp_per_degC[0]");
}

TEST(LinearStage, UnusedAxisOutputsZero) {
  const LinearStage s = LinearStage::identity(1);
  const double raw[3] = {1.5, 7.0, 9.0};
  const auto out = s.evaluate(raw, 25.0);
  EXPECT_EQ(out[0], 1.5);
  EXPECT_EQ(out[1], 0.0);
  EXPECT_EQ(out[2], 0.0);
}

TEST(LinearStage, ValidationNamesTheField) {
  LinearStage s = three_axis();
  s.scale_matrix[1][2] = std::numeric_limits<double>::quiet_NaN();
  ASSERT_FALSE(s.validate().ok());
  EXPECT_EQ(s.validate().error().where, "scale_matrix[1][2]");

  s = three_axis();
  s.bias_dps[0][3] = 1.0;  // degree is 2
  ASSERT_FALSE(s.validate().ok());
  EXPECT_EQ(s.validate().error().where, "bias_dps[0][3]");

  s = LinearStage::identity(2);
  s.scale_matrix[2][2] = 1.0;  // axis 2 does not exist
  ASSERT_FALSE(s.validate().ok());
  EXPECT_EQ(s.validate().error().where, "scale_matrix[2][2]");

  s = three_axis();
  s.quadratic_per_dps[1] = std::numeric_limits<double>::infinity();
  EXPECT_EQ(s.validate().error().where, "quadratic_per_dps[1]");

  s = three_axis();
  s.axes = 4;
  EXPECT_EQ(s.validate().error().where, "axes");
  s = three_axis();
  s.bias_degree = -1;
  EXPECT_EQ(s.validate().error().where, "bias_degree");
  s = three_axis();
  s.reference_temp_degC = std::numeric_limits<double>::infinity();
  EXPECT_EQ(s.validate().error().where, "reference_temp_degC");
}

}  // namespace
}  // namespace gyrogate::model
