#include "model/training/lead_response.hpp"

#include <cmath>
#include <numbers>
#include <vector>

#include <gtest/gtest.h>

namespace gyrogate::model::training {
namespace {

const SensorDynamics kSensor{2, 262.0, 2000.0};

TEST(LeadResponse, TheIdentityFilterIsTheRawSensor) {
  const LeadResponse r = lead_response(kSensor, std::vector<double>{1.0});
  EXPECT_DOUBLE_EQ(r.compensated.overshoot_percent, r.raw.overshoot_percent);
  EXPECT_DOUBLE_EQ(r.compensated.settling_ms, r.raw.settling_ms);
  EXPECT_NEAR(r.max_gain_db, 0.0, 1e-9);  // at DC
  EXPECT_NEAR(r.max_error_ratio, 1.0, 1e-9);
  EXPECT_TRUE(r.meets_contracts);
  // The Butterworth's group delay at DC: sqrt(2) / (2 pi fw) of the analog prototype at the
  // pre-warped cutoff fw = (fs / pi) tan(pi fc / fs) = 277.8 Hz: 0.810 ms, 1.62 samples at 2 kHz;
  // -3 dB at the cutoff, so flat within 0.5 dB well below it.
  const double warped_hz = 2000.0 / std::numbers::pi * std::tan(std::numbers::pi * 262.0 / 2000.0);
  EXPECT_NEAR(r.raw_group_delay_ms, 1000.0 * std::sqrt(2.0) / (2.0 * std::numbers::pi * warped_hz),
              1e-3);
  EXPECT_NEAR(r.raw_lag_10hz_samples, 1.62, 0.01);
  EXPECT_GT(r.flat_bandwidth_hz, 100.0);
  EXPECT_LT(r.flat_bandwidth_hz, 262.0);
  EXPECT_NEAR(r.vibration[1].frequency_hz, 120.0, 0.0);
  EXPECT_LT(r.vibration[1].raw_db, 0.0);
}

TEST(LeadResponse, APureLeadIsCaughtByTheGainContract) {
  // 2 x[n] - x[n - 1]: a strong lead whose gain grows to 3 (9.5 dB) at Nyquist.
  const LeadResponse r = lead_response(kSensor, std::vector<double>{2.0, -1.0});
  EXPECT_GT(r.max_gain_db, 0.5);
  EXPECT_FALSE(r.meets_contracts);
  EXPECT_LT(r.compensated_lag_10hz_samples, r.raw_lag_10hz_samples - 0.9);
}

TEST(LeadResponse, StepMetricsOfAKnownResponse) {
  // A ramp from 0 to 1 over samples 0..10 then 1.1 at 11 and 1 after: at 1 kHz.
  std::vector<double> s;
  for (int n = 0; n <= 10; ++n) s.push_back(n / 10.0);
  s.push_back(1.1);
  for (int n = 0; n < 20; ++n) s.push_back(1.0);
  const StepMetrics m = step_metrics(s, 1000.0);
  EXPECT_NEAR(m.overshoot_percent, 10.0, 1e-9);
  EXPECT_NEAR(m.rise_10_90_ms, 8.0, 1e-9);
  EXPECT_NEAR(m.delay_ms, 5.0, 1e-9);
  EXPECT_NEAR(m.settling_ms, 12.0, 1e-9);  // sample 11 is the last outside 2 %
}

}  // namespace
}  // namespace gyrogate::model::training
