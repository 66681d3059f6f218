// The packed compensators of the data path against the per-axis Compensators they stand for:
// bit for bit, over streams, resets and subsets of the axes.
#include "model/axis_compensator_pack.hpp"

#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <memory>
#include <random>

#include "tests/support/allocation_counter.hpp"

namespace gyrogate::model {
namespace {

// An untrained but valid network of any shape: random weights, normalisation and activation.
std::shared_ptr<const ElmModel> random_model(std::mt19937_64& rng, int neurons, int taps,
                                             bool temperature, bool residual) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  ElmModel m;
  m.layout.delay_taps = taps;
  m.layout.temperature = temperature;
  m.activation = Activation::improved(1.0 + u(rng), 0.5 * u(rng), 1.0 + 0.5 * u(rng));
  const int d = m.layout.dimension();
  m.normalisation.input_offset = Eigen::VectorXd::NullaryExpr(d, [&] { return 3.0 * u(rng); });
  m.normalisation.input_scale =
      Eigen::VectorXd::NullaryExpr(d, [&] { return 40.0 + 20.0 * u(rng); });
  m.normalisation.target_offset = u(rng);
  m.normalisation.target_scale = 50.0 + 10.0 * u(rng);
  m.input_weights = Eigen::MatrixXd::NullaryExpr(neurons, d, [&] { return u(rng); });
  m.hidden_biases = Eigen::VectorXd::NullaryExpr(neurons, [&] { return 0.5 + 0.5 * u(rng); });
  m.output_weights = Eigen::VectorXd::NullaryExpr(neurons, [&] { return 2.0 * u(rng); });
  m.output_bias = 0.1 * u(rng);
  m.residual = residual;
  EXPECT_TRUE(m.validate().ok());
  return std::make_shared<const ElmModel>(std::move(m));
}

bool same_bits(double a, double b) {
  return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b);
}

TEST(AxisCompensatorPack, EveryAxisEqualsItsCompensatorBitForBit) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> rate(-200.0, 200.0);
  // Shapes around the kernel's 8 lanes (1, 7, 8, 9, 20, 64 neurons), with and without taps,
  // temperature and the residual form; the gateway bench's shape (20 neurons, 1 tap) first.
  const int neurons[] = {20, 1, 7, 8, 9, 64, 33, 256};
  const int taps[] = {1, 1, 3, 1, 16, 2, 64, 5};
  for (std::size_t shape = 0; shape < std::size(neurons); ++shape) {
    std::array<AxisCompensator, 3> single;
    for (std::size_t a = 0; a < 3; ++a) {
      const int l = std::max(1, neurons[shape] - static_cast<int>(a));
      single[a] =
          AxisCompensator(random_model(rng, l, std::max(1, taps[shape] - static_cast<int>(a)),
                                       (shape + a) % 2 == 1, (shape + a) % 3 == 0));
    }
    AxisCompensatorPack pack(single);
    for (std::size_t a = 0; a < 3; ++a) EXPECT_FALSE(pack.is_bypass(a));
    for (int n = 0; n < 300; ++n) {
      if (n == 150) {  // a reopened stream: every delay line starts again
        pack.reset();
        for (AxisCompensator& c : single) c.reset();
      }
      const AxisCompensatorPack::Rates raw = {rate(rng), rate(rng), rate(rng)};
      const double temp_degC = 20.0 + 0.01 * n;
      AxisCompensatorPack::Rates out{};
      pack.correct(raw, temp_degC, 7U, out);
      for (std::size_t a = 0; a < 3; ++a) {
        const double want = single[a].correct(raw[a], temp_degC);
        ASSERT_TRUE(same_bits(out[a], want)) << "shape " << shape << ", axis " << a << ", sample "
                                             << n << ": " << out[a] << " != " << want;
      }
    }
  }
}

TEST(AxisCompensatorPack, BypassAxesPassTheirRawRateAndAxesNotAskedForStayUntouched) {
  std::mt19937_64 rng(11);
  const auto x = random_model(rng, 20, 1, false, false);
  const auto z = random_model(rng, 12, 4, true, false);
  AxisCompensatorPack pack({AxisCompensator(x), AxisCompensator{}, AxisCompensator(z)});
  EXPECT_FALSE(pack.is_bypass(0));
  EXPECT_TRUE(pack.is_bypass(1));
  EXPECT_FALSE(pack.is_bypass(2));
  AxisCompensator cx(x), cz(z);
  for (int n = 0; n < 50; ++n) {
    const double r = -10.0 + 0.5 * n;
    AxisCompensatorPack::Rates out = {-1.0, -2.0, -3.0};
    // x and y only (a two-axis layout): z is neither computed nor advanced.
    pack.correct({r, r + 1.0, r + 2.0}, 25.0, 3U, out);
    EXPECT_TRUE(same_bits(out[0], cx.correct(r, 25.0)));
    EXPECT_EQ(out[1], r + 1.0);
    EXPECT_EQ(out[2], -3.0);
  }
  // z's delay line starts with the first sample it is given, as a fresh AxisCompensator's does.
  for (int n = 0; n < 10; ++n) {
    const double r = 3.0 * n;
    AxisCompensatorPack::Rates out{};
    pack.correct({r, r, r}, 30.0, 4U, out);
    EXPECT_TRUE(same_bits(out[2], cz.correct(r, 30.0)));
    EXPECT_EQ(out[0], 0.0);
  }
  const AxisCompensatorPack none;
  for (std::size_t a = 0; a < 3; ++a) EXPECT_TRUE(none.is_bypass(a));
  AxisCompensatorPack bypass;
  AxisCompensatorPack::Rates out{};
  bypass.correct({1.5, -2.5, 3.5}, 0.0, 7U, out);
  EXPECT_EQ(out, (AxisCompensatorPack::Rates{1.5, -2.5, 3.5}));
}

#if defined(GYROGATE_COUNTS_ALLOCATIONS)
TEST(AxisCompensatorPack, CopyCorrectAndResetAllocateNothing) {
  std::mt19937_64 rng(3);
  AxisCompensatorPack pack({AxisCompensator(random_model(rng, 20, 1, false, false)),
                            AxisCompensator(random_model(rng, 20, 1, false, false)),
                            AxisCompensator(random_model(rng, 20, 8, true, true))});
  const long before = testing::allocation_count();
  AxisCompensatorPack copy = pack;
  AxisCompensatorPack::Rates out{};
  for (int n = 0; n < 100; ++n) copy.correct({0.1 * n, -0.2 * n, 0.3 * n}, 25.0, 7U, out);
  copy.reset();
  copy.correct({1.0, 2.0, 3.0}, 25.0, 7U, out);
  EXPECT_EQ(testing::allocation_count(), before);
  EXPECT_TRUE(std::isfinite(out[2]));
}
#endif

}  // namespace
}  // namespace gyrogate::model
