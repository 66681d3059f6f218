#include "calib/sim/low_pass_filter.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace gyrogate::calib {
namespace {

constexpr double kFs = 2000.0;

// Amplitude ratio and phase (rad) of the filter's steady-state response to a unit sine at f_hz,
// by projecting the output on sin and cos over whole periods after a settling second.
struct Response {
  double gain;
  double phase_rad;
};
Response measure(const SensorBandwidth& bandwidth, double f_hz) {
  LowPassFilter filter = LowPassFilter::create(bandwidth, kFs).value();
  const double w = 2.0 * std::numbers::pi * f_hz / kFs;
  const int settle = static_cast<int>(kFs);
  const int n = static_cast<int>(kFs);  // 1 s: whole periods for f in whole Hz
  double s = 0.0, c = 0.0;
  for (int k = 0; k < settle + n; ++k) {
    const double y = filter.next(std::sin(w * k));
    if (k >= settle) {
      s += y * std::sin(w * k);
      c += y * std::cos(w * k);
    }
  }
  s *= 2.0 / n;
  c *= 2.0 / n;
  return {std::hypot(s, c), std::atan2(c, s)};
}

TEST(LowPassFilter, FirstOrderAmplitudeAndPhaseAtAKnownFrequency) {
  // fc = 50 Hz, f = 10 Hz: the analog first order gives 1 / sqrt(1 + 0.04) = 0.98058 and
  // -atan(0.2) = -11.31 degrees; the bilinear transform's warping is 0.1 % at 10 Hz.
  const Response r = measure({50.0, 1}, 10.0);
  EXPECT_NEAR(r.gain, 1.0 / std::sqrt(1.04), 0.002);
  EXPECT_NEAR(r.phase_rad * 180.0 / std::numbers::pi, -std::atan(0.2) * 180.0 / std::numbers::pi,
              0.1);
}

TEST(LowPassFilter, SecondOrderButterworthIsMinus3dBAtTheCutoff) {
  const Response at_cutoff = measure({100.0, 2}, 100.0);
  EXPECT_NEAR(at_cutoff.gain, std::sqrt(0.5), 0.002);
  EXPECT_NEAR(at_cutoff.phase_rad, -0.5 * std::numbers::pi, 0.01);  // -90 degrees at fc
  // An octave above: the analog 1 / sqrt(1 + x^4) at the warped ratio
  // x = tan(pi 200 / fs) / tan(pi 100 / fs) = 2.0515, 0.2312 (the analog at x = 2: 0.2425).
  const double x =
      std::tan(std::numbers::pi * 200.0 / kFs) / std::tan(std::numbers::pi * 100.0 / kFs);
  EXPECT_NEAR(measure({100.0, 2}, 200.0).gain, 1.0 / std::sqrt(1.0 + x * x * x * x), 1e-3);
}

TEST(LowPassFilter, ConstantPassesFromTheFirstSampleAndNoFilterIsIdentity) {
  LowPassFilter filter = LowPassFilter::create({256.0, 2}, kFs).value();
  for (int k = 0; k < 10; ++k) EXPECT_DOUBLE_EQ(filter.next(-20.0), -20.0);
  LowPassFilter none = LowPassFilter::create({0.0, 2}, kFs).value();
  EXPECT_TRUE(none.pass_through());
  EXPECT_EQ(none.next(1.2345), 1.2345);
}

TEST(LowPassFilter, RefusesACutoffAtOrAboveNyquistAndABadOrder) {
  Expected<LowPassFilter> high = LowPassFilter::create({1000.0, 1}, kFs);
  ASSERT_FALSE(high.ok());
  EXPECT_EQ(high.error().where, "bandwidth.cutoff_hz");
  Expected<LowPassFilter> order = LowPassFilter::create({100.0, 3}, kFs);
  ASSERT_FALSE(order.ok());
  EXPECT_EQ(order.error().where, "bandwidth.order");
}

}  // namespace
}  // namespace gyrogate::calib
