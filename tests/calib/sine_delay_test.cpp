// sine_delay: a known delay, a lead, a first-order low-pass's delay, noise, and the refusals.
#include "calib/evaluation/sine_delay.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>
#include <vector>

namespace gyrogate::calib {
namespace {

constexpr double kRateHz = 1000.0;

std::vector<double> sine(double f_hz, double delay_s, std::size_t n, double offset = 0.0) {
  std::vector<double> x(n);
  for (std::size_t i = 0; i < n; ++i) {
    const double t = static_cast<double>(i) / kRateHz - delay_s;
    x[i] = offset + 20.0 * std::sin(2.0 * std::numbers::pi * f_hz * t + 0.3);
  }
  return x;
}

TEST(SineDelay, AWholeSampleDelayIsFoundAtOneAndTenHertz) {
  for (const double f : {1.0, 10.0}) {
    const auto ref = sine(f, 0.0, 5000);
    const auto out = sine(f, 3.0 / kRateHz, 5000, 0.7);  // 3 samples late, and an offset
    const auto d = sine_delay(ref, out, f, kRateHz);
    ASSERT_TRUE(d);
    EXPECT_NEAR(d->delay_samples, 3.0, 1e-6) << f;
    EXPECT_NEAR(d->delay_s, 0.003, 1e-9) << f;
    EXPECT_NEAR(d->reference_amplitude, 20.0, 1e-6);
    EXPECT_NEAR(d->output_amplitude, 20.0, 1e-6);
  }
}

TEST(SineDelay, ALeadIsNegativeAndNoDelayIsZero) {
  const auto ref = sine(10.0, 0.0, 4000);
  EXPECT_NEAR(sine_delay(ref, sine(10.0, -0.002, 4000), 10.0, kRateHz)->delay_samples, -2.0, 1e-6);
  EXPECT_NEAR(sine_delay(ref, ref, 10.0, kRateHz)->delay_s, 0.0, 1e-12);
}

TEST(SineDelay, AFirstOrderLowPassDelaysByItsLowFrequencyGroupDelay) {
  // y[n] = beta y[n-1] + (1 - beta) x[n]: at f far below the corner its delay is
  // beta / (1 - beta) sample periods (the group delay of H(z) = (1 - beta) / (1 - beta z^-1) at 0).
  const double beta = std::exp(-2.0 * std::numbers::pi * 100.0 / kRateHz);  // corner ~100 Hz
  const auto ref = sine(1.0, 0.0, 10000);
  std::vector<double> out(ref.size());
  double y = ref[0];
  for (std::size_t i = 0; i < ref.size(); ++i) out[i] = y = beta * y + (1.0 - beta) * ref[i];
  const auto d = sine_delay(ref, out, 1.0, kRateHz);
  ASSERT_TRUE(d);
  EXPECT_NEAR(d->delay_samples, beta / (1.0 - beta), 1e-3);
}

TEST(SineDelay, WhiteNoiseMovesTheEstimateLittle) {
  std::mt19937 gen(7);
  std::normal_distribution<double> noise(0.0, 0.5);
  const auto ref = sine(10.0, 0.0, 20000);
  auto out = sine(10.0, 0.001, 20000);
  for (double& v : out) v += noise(gen);
  EXPECT_NEAR(sine_delay(ref, out, 10.0, kRateHz)->delay_samples, 1.0, 0.05);
}

TEST(SineDelay, Refusals) {
  const auto ref = sine(1.0, 0.0, 100);
  const std::vector<double> shorter(ref.begin(), ref.end() - 1);
  const std::vector<double> flat(ref.size(), 1.0);
  EXPECT_FALSE(sine_delay(ref, shorter, 1.0, kRateHz));
  EXPECT_FALSE(sine_delay(flat, ref, 1.0, kRateHz));  // no sine in the reference
  EXPECT_FALSE(sine_delay(ref, ref, 0.0, kRateHz));
  EXPECT_FALSE(sine_delay(ref, ref, 1.0, std::nan("")));
}

}  // namespace
}  // namespace gyrogate::calib
