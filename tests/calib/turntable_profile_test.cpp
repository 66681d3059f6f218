#include "calib/sim/turntable_profile.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>

namespace gyrogate::calib {
namespace {

constexpr double kPi = std::numbers::pi;

TEST(RateProfile, DefaultAndConstant) {
  EXPECT_EQ(RateProfile().rate_dps(3.0), 0.0);
  const RateProfile constant = RateProfile::constant(-20.0);
  for (double t : {-1.0, 0.0, 0.7, 1e6}) EXPECT_EQ(constant.rate_dps(t), -20.0);
  EXPECT_EQ(constant.duration_s(), 0.0);
}

TEST(RateProfile, StepsHoldEachRateOnItsHalfOpenInterval) {
  const RateProfile steps = RateProfile::steps({{1.0, 0.0}, {0.5, -1.0}, {2.0, -20.0}});
  EXPECT_EQ(steps.rate_dps(-0.1), 0.0);  // before 0: the first rate
  EXPECT_EQ(steps.rate_dps(0.0), 0.0);
  EXPECT_EQ(steps.rate_dps(0.999), 0.0);
  EXPECT_EQ(steps.rate_dps(1.0), -1.0);  // a boundary belongs to the next step
  EXPECT_EQ(steps.rate_dps(1.25), -1.0);
  EXPECT_EQ(steps.rate_dps(1.5), -20.0);
  EXPECT_EQ(steps.rate_dps(3.4), -20.0);
  EXPECT_EQ(steps.rate_dps(100.0), -20.0);  // after the end: the last rate held
  EXPECT_DOUBLE_EQ(steps.duration_s(), 3.5);
}

TEST(RateProfile, SineWithOffsetAndPhase) {
  const RateProfile sine = RateProfile::sine(2.0, 1.0, -5.0);
  EXPECT_NEAR(sine.rate_dps(0.0), -5.0, 1e-12);
  EXPECT_NEAR(sine.rate_dps(0.25), -3.0, 1e-12);
  EXPECT_NEAR(sine.rate_dps(0.75), -7.0, 1e-12);
  EXPECT_NEAR(sine.rate_dps(1.25), -3.0, 1e-12);
  const RateProfile cosine = RateProfile::sine(0.5, 10.0, 0.0, kPi / 2.0);
  EXPECT_NEAR(cosine.rate_dps(0.0), 0.5, 1e-12);
  EXPECT_NEAR(cosine.rate_dps(0.05), -0.5, 1e-12);  // half a period of 10 Hz
  EXPECT_EQ(sine.duration_s(), 0.0);
}

TEST(RateProfile, LinearChirpSweepsFromF0ToF1) {
  const double f0 = 1.0, f1 = 5.0, T = 2.0;
  const RateProfile chirp = RateProfile::chirp(3.0, f0, f1, T, 1.0);
  const auto phase = [&](double t) { return 2.0 * kPi * (f0 * t + (f1 - f0) * t * t / (2.0 * T)); };
  for (double t : {0.0, 0.1, 0.77, 1.5, 2.0}) {
    EXPECT_NEAR(chirp.rate_dps(t), 1.0 + 3.0 * std::sin(phase(t)), 1e-12) << t;
  }
  // After T: continues at f1, phase-continuous at T.
  EXPECT_NEAR(chirp.rate_dps(T + 1e-9), chirp.rate_dps(T), 1e-6);
  for (double t : {2.1, 2.37, 3.0}) {
    EXPECT_NEAR(chirp.rate_dps(t + 1.0 / f1), chirp.rate_dps(t), 1e-9) << t;  // period 1/f1
  }
  // Before 0: at f0.
  EXPECT_NEAR(chirp.rate_dps(-0.25), 1.0 + 3.0 * std::sin(-2.0 * kPi * 0.25), 1e-12);
  EXPECT_EQ(chirp.duration_s(), T);
}

TEST(RateProfile, SumAddsParts) {
  const RateProfile sum =
      RateProfile::sum({RateProfile::steps({{1.0, -2.0}, {1.0, -10.0}}),
                        RateProfile::sine(2.5, 1.0), RateProfile::constant(0.5)});
  EXPECT_NEAR(sum.rate_dps(0.25), -2.0 + 2.5 + 0.5, 1e-12);
  EXPECT_NEAR(sum.rate_dps(1.75), -10.0 - 2.5 + 0.5, 1e-12);
  EXPECT_DOUBLE_EQ(sum.duration_s(), 2.0);
}

TEST(RateProfile, SequenceGivesEachSegmentItsLocalTime) {
  const RateProfile sequence = RateProfile::sequence({
      {1.0, RateProfile::constant(0.0)},
      {2.0, RateProfile::sine(1.0, 1.0)},  // starts at its own t = 0
      {1.0, RateProfile::steps({{0.5, -1.0}, {0.5, -20.0}})},
  });
  EXPECT_EQ(sequence.rate_dps(-5.0), 0.0);
  EXPECT_EQ(sequence.rate_dps(0.5), 0.0);
  EXPECT_NEAR(sequence.rate_dps(1.0), 0.0, 1e-12);  // sine at local 0
  EXPECT_NEAR(sequence.rate_dps(1.25), 1.0, 1e-12);
  EXPECT_NEAR(sequence.rate_dps(2.75), -1.0, 1e-12);
  EXPECT_EQ(sequence.rate_dps(3.0), -1.0);
  EXPECT_EQ(sequence.rate_dps(3.5), -20.0);
  EXPECT_EQ(sequence.rate_dps(10.0), -20.0);  // the last segment continues
  EXPECT_DOUBLE_EQ(sequence.duration_s(), 4.0);
}

TEST(RateProfile, CopiesAreIndependentValues) {
  RateProfile a = RateProfile::constant(1.0);
  const RateProfile b = a;
  a = RateProfile::constant(2.0);
  EXPECT_EQ(b.rate_dps(0.0), 1.0);
  EXPECT_EQ(a.rate_dps(0.0), 2.0);
}

TEST(RateProfile, ValidateNamesTheElement) {
  EXPECT_TRUE(RateProfile::sine(1.0, 1.0).validate().ok());
  EXPECT_EQ(RateProfile::steps({}).validate().error().message(), "steps: needs at least one step");
  EXPECT_EQ(RateProfile::steps({{1.0, 0.0}, {0.0, 1.0}}).validate().error().where,
            "steps[1].duration_s");
  EXPECT_EQ(RateProfile::sine(1.0, -1.0).validate().error().where, "sine.frequency_hz");
  EXPECT_EQ(RateProfile::constant(std::numeric_limits<double>::infinity()).validate().error().where,
            "constant.rate_dps");
  EXPECT_EQ(RateProfile::chirp(1.0, 1.0, 2.0, 0.0).validate().error().where, "chirp.duration_s");
  const RateProfile nested = RateProfile::sequence(
      {{1.0, RateProfile::constant(0.0)},
       {1.0,
        RateProfile::sum({RateProfile::constant(0.0), RateProfile::sine(1.0, std::nan(""))})}});
  EXPECT_EQ(nested.validate().error().where, "sequence[1].sum[1].sine.frequency_hz");
  EXPECT_EQ(RateProfile::sequence({{-1.0, RateProfile()}}).validate().error().where,
            "sequence[0].duration_s");
  EXPECT_EQ(RateProfile::sum({}).validate().error().where, "sum");
}

TEST(TurntableProfile, AxesCanShareOrDiffer) {
  const TurntableProfile same = TurntableProfile::same(RateProfile::constant(-1.0));
  EXPECT_EQ(same.rate_x_dps(0.3), -1.0);
  EXPECT_EQ(same.rate_y_dps(0.3), -1.0);
  const TurntableProfile two{RateProfile::constant(-20.0), RateProfile::sine(1.0, 1.0)};
  EXPECT_EQ(two.rate_x_dps(0.25), -20.0);
  EXPECT_NEAR(two.rate_y_dps(0.25), 1.0, 1e-12);
  EXPECT_TRUE(two.validate().ok());
  const TurntableProfile bad{RateProfile(), RateProfile::steps({})};
  EXPECT_EQ(bad.validate().error().where, "y.steps");
}

TEST(TurntableProfile, ZIsAnAxisOfItsOwn) {
  EXPECT_EQ(TurntableProfile::same(RateProfile::constant(-1.0)).rate_z_dps(0.3), -1.0);
  // Two axes given: z turns at 0 deg/s.
  const TurntableProfile two{RateProfile::constant(-20.0), RateProfile::sine(1.0, 1.0)};
  EXPECT_EQ(two.rate_z_dps(0.25), 0.0);
  const TurntableProfile three{RateProfile::constant(1.0), RateProfile::constant(2.0),
                               RateProfile::steps({{0.5, -3.0}, {1.0, 4.0}})};
  EXPECT_EQ(three.rate_z_dps(0.25), -3.0);
  EXPECT_EQ(three.rate_z_dps(0.75), 4.0);
  EXPECT_EQ(three.rate_y_dps(0.75), 2.0);
  const TurntableProfile bad{RateProfile(), RateProfile(), RateProfile::sine(1.0, -1.0)};
  EXPECT_EQ(bad.validate().error().where, "z.sine.frequency_hz");
}

}  // namespace
}  // namespace gyrogate::calib

namespace gyrogate::calib {
namespace {

TEST(RateProfileRamp, LinearBetweenItsEndsAndHeldOutside) {
  const RateProfile ramp = RateProfile::ramp(-100.0, 100.0, 10.0);
  EXPECT_EQ(ramp.rate_dps(-1.0), -100.0);
  EXPECT_EQ(ramp.rate_dps(0.0), -100.0);
  EXPECT_DOUBLE_EQ(ramp.rate_dps(2.5), -50.0);
  EXPECT_DOUBLE_EQ(ramp.rate_dps(5.0), 0.0);
  EXPECT_EQ(ramp.rate_dps(10.0), 100.0);
  EXPECT_EQ(ramp.rate_dps(12.0), 100.0);
  EXPECT_EQ(ramp.duration_s(), 10.0);
  const Status bad = RateProfile::sum({RateProfile::ramp(0.0, 1.0, 0.0)}).validate();
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.error().where, "sum[0].ramp.duration_s");
}

}  // namespace
}  // namespace gyrogate::calib
