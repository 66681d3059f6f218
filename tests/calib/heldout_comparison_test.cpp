// The held-out comparison end to end on the simulator, mpu6000 at 500 Hz (its 256 Hz bandwidth
// is then above the band and left out, so the figures are about calibration, not lag), every
// method tuned on the calibration run: the table's shape, ours never worse than raw on any of
// the first nine held-out recordings and axis, and ours near the floor where the recording stays
// inside what the calibration run covered (accuracy with margins, no durations).
#include "calib/evaluation/heldout_comparison.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdio>
#include <set>

#include "calib/sim/simulation_scenarios.hpp"

namespace gyrogate::calib {
namespace {

class HeldOutComparisonTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    HeldOutComparisonOptions o;
    o.preset = "mpu6000";
    // The linear gyro (without issue 27's acceleration and thermal terms): what the linear stage
    // alone reaches. With them, ours without residual networks stays 2.5 to 3.7 times the floor
    // on heldout-steps (measured when they came in).
    o.errors = "none";
    o.sample_rate_hz = 500.0;
    o.baselines.experiment.pso_iterations = 5;
    o.baselines.experiment.swarm_size = 6;
    o.baselines.experiment.threads = 2;
    o.baselines.decimation = 20;
    o.ours.threads = 2;
    auto c = run_held_out_comparison(o);
    ASSERT_TRUE(c) << c.error().message();
    comparison_ = new HeldOutComparison(std::move(c).value());
  }
  static void TearDownTestSuite() { delete comparison_; }
  static const HeldOutRow& row(const std::string& recording, std::size_t axis,
                               const std::string& method) {
    for (const HeldOutRow& r : comparison_->rows) {
      if (r.recording == recording && r.axis == axis && r.method == method) return r;
    }
    throw std::runtime_error("no row " + recording + " " + method);
  }
  static inline HeldOutComparison* comparison_ = nullptr;
};

TEST_F(HeldOutComparisonTest, NineteenRecordingsThreeAxesSevenMethods) {
  EXPECT_EQ(comparison_->rows.size(), 19U * 3U * 7U);
  std::set<std::string> methods, recordings;
  for (const HeldOutRow& r : comparison_->rows) {
    methods.insert(r.method);
    recordings.insert(r.recording);
  }
  EXPECT_EQ(recordings.size(), 19U);
  EXPECT_EQ(methods, (std::set<std::string>{"raw", std::string(to_string(Method::kImprovedElm)),
                                            std::string(to_string(Method::kStandardElm)),
                                            std::string(to_string(Method::kKalman)),
                                            std::string(to_string(Method::kWavelet)), "ours",
                                            "causal floor"}));
  EXPECT_TRUE(row("heldout-sine-10hz", 0, "ours").lag_samples.has_value());
  EXPECT_FALSE(row("heldout-steps", 0, "ours").lag_samples.has_value());
}

// On every recording, issue 23's shocks, vibration at 60 / 120 / 200 Hz and broadband motion
// to 250 Hz included.
TEST_F(HeldOutComparisonTest, OursIsNeverWorseThanRaw) {
  for (const HeldOutRow& r : comparison_->rows) {
    if (r.method != "ours") continue;
    std::printf("%s axis %zu: ours / raw MSE %.3f\n", r.recording.c_str(), r.axis,
                r.mse_dps2 / row(r.recording, r.axis, "raw").mse_dps2);
    EXPECT_LE(r.mse_dps2, 1.02 * row(r.recording, r.axis, "raw").mse_dps2)
        << r.recording << " axis " << r.axis;
  }
}

TEST_F(HeldOutComparisonTest, UnderTheDefaultContractsTheCausalFloorIsOurs) {
  // At 500 Hz the sensor's 256 Hz low-pass is left out: no lag is identified, and ours and the
  // best filter fitted on each recording are both the identity (so would they be at 2 kHz under
  // the default error bound): ours over its causal floor is 1.
  for (const HeldOutRow& r : comparison_->rows) {
    if (r.method != "ours") continue;
    EXPECT_NEAR(r.mse_dps2, row(r.recording, r.axis, "causal floor").mse_dps2, 1e-12 * r.mse_dps2)
        << r.recording << " axis " << r.axis;
  }
  const std::string table = held_out_comparison_markdown(*comparison_);
  EXPECT_NE(table.find("Ours over its causal floor"), std::string::npos);
  EXPECT_NE(table.find("| heldout-steps | 1 | 1 | 1 |"), std::string::npos);
}

TEST_F(HeldOutComparisonTest, OursIsNearTheFloorInsideTheCalibratedRangeAndAtRest) {
  for (const char* name : {"heldout-steps", "heldout-thermal-ramp", "heldout-one-axis"}) {
    for (std::size_t a = 0; a < 3; ++a) {
      EXPECT_LT(row(name, a, "ours").mse_over_floor, 1.5) << name << " axis " << a;
    }
  }
  // The raw gyro is far from it there (scale, misalignment, bias over temperature).
  EXPECT_GT(row("heldout-steps", 0, "raw").mse_over_floor, 5.0);
}

}  // namespace
}  // namespace gyrogate::calib
