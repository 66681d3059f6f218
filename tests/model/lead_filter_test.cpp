#include "model/lead_filter.hpp"

#include <cmath>
#include <vector>

#include <gtest/gtest.h>

namespace gyrogate::model {
namespace {

using Row = std::array<double, 3>;

TEST(LeadFilter, TheIdentityPassesTheCurrentRawRates) {
  const LeadFilter f = LeadFilter::identity(3);
  ASSERT_TRUE(f.validate().ok());
  EXPECT_TRUE(f.is_identity());
  const std::vector<Row> history = {{1.5, -2.0, 3.25}};
  EXPECT_EQ(f.apply(history), (Row{1.5, -2.0, 3.25}));
}

TEST(LeadFilter, EachAxisIsItsOwnFirFilterOverThePastSamples) {
  LeadFilter f = LeadFilter::identity(2);
  f.taps = 3;
  f.coefficients[0] = {2.0, -1.5, 0.5};  // sums to 1
  f.coefficients[1] = {1.25, -0.25, 0.0};
  ASSERT_TRUE(f.validate().ok()) << f.validate().error().message();
  const std::vector<Row> history = {{10.0, 4.0, 99.0}, {8.0, 2.0, 99.0}, {6.0, 1.0, 99.0}};
  const Row out = f.apply(history);
  EXPECT_DOUBLE_EQ(out[0], 2.0 * 10.0 - 1.5 * 8.0 + 0.5 * 6.0);  // 11
  EXPECT_DOUBLE_EQ(out[1], 1.25 * 4.0 - 0.25 * 2.0);             // 4.5
  EXPECT_EQ(out[2], 0.0);                                        // beyond the filter's axes
  // Unit gain at DC: a constant rate passes unchanged.
  const std::vector<Row> still(3, Row{7.0, -3.0, 0.0});
  EXPECT_DOUBLE_EQ(f.apply(still)[0], 7.0);
  EXPECT_DOUBLE_EQ(f.apply(still)[1], -3.0);
}

TEST(LeadFilter, ValidationNamesTheFieldAndTheRule) {
  LeadFilter f = LeadFilter::identity(3);
  f.taps = 2;
  f.coefficients[1] = {1.2, -0.1};  // sums to 1.1
  f.coefficients[0] = {1.5, -0.5};
  f.coefficients[2] = {1.0, 0.0};
  auto s = f.validate();
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.error().where, "coefficients[1]");
  EXPECT_NE(s.error().what.find("sum to 1"), std::string::npos) << s.error().what;

  f.coefficients[1] = {1.0, 0.0};
  f.coefficients[0][2] = 0.5;  // beyond the 2 taps
  EXPECT_EQ(f.validate().error().where, "coefficients[0][2]");

  f = LeadFilter::identity(1);
  f.coefficients[2] = {0.5, 0.5};  // an axis the filter does not have must be the identity's
  EXPECT_EQ(f.validate().error().where, "coefficients[2][0]");

  f = LeadFilter::identity(3);
  f.taps = LeadFilter::kMaxTaps + 1;
  EXPECT_EQ(f.validate().error().where, "taps");
  f = LeadFilter::identity(3);
  f.coefficients[0][0] = std::nan("");
  EXPECT_EQ(f.validate().error().where, "coefficients[0][0]");
}

}  // namespace
}  // namespace gyrogate::model
