// Bias capture on the simulator: the STIM300 preset at rest for 5 s, its frames through the
// data path (frame decoder, bypass, trim, the serial thread's sums), evaluated by the rule of
// gateway/bias_capture.hpp. In 20 seeded runs the residual bias (captured minus the simulated
// unit's bias) is within 3 standard uncertainties; a moving recording is refused; the rule's
// edge cases.
#include "gateway/bias_capture.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <vector>

#include "calib/sim/gyro_presets.hpp"
#include "calib/sim/simulator.hpp"
#include "calib/sim/turntable_profile.hpp"
#include "gateway/data_path.hpp"
#include "protocol/frame_encoder.hpp"
#include "protocol/frame_presets.hpp"

namespace gyrogate::gateway {
namespace {

constexpr double kRateHz = 500.0;
constexpr double kSeconds = 5.0;

struct Discard final : DataPathOutput {
  void send_frame(const protocol::CanFrameBytes&) override {}
  void on_sample(const CompensatedSample&) override {}
};

// The recording's frames through a DataPath (no model: bypass; trims `trim_x`, `trim_y`) with
// the capture running over all of them; the estimate of the default rule.
BiasEstimate capture(const protocol::Recording& rec, double trim_x = 0.0, double trim_y = 0.0) {
  DataPathOptions o;
  o.frame = protocol::stim300_rate_layout();
  o.can = protocol::default_can_layout();
  o.bias_trim_x_dps = trim_x;
  o.bias_trim_y_dps = trim_y;
  auto created = DataPath::create(o);
  EXPECT_TRUE(created.ok());
  DataPath path = std::move(created).value();
  const protocol::FrameEncoder encoder(o.frame);
  std::vector<std::uint8_t> bytes;
  for (std::size_t i = 0; i < rec.raw_x_dps.size(); ++i) {
    protocol::GyroSample s;
    s.rate_x_dps = rec.raw_x_dps[i];
    s.rate_y_dps = rec.raw_y_dps[i];
    s.counter = static_cast<std::uint32_t>(i);
    (void)encoder.append(s, bytes);
  }
  path.start_bias_capture(7);
  Discard out;
  path.on_bytes(bytes, out);
  path.stop_bias_capture();
  const BiasSums sums = path.state().bias;
  EXPECT_EQ(sums.capture_id, 7U);
  EXPECT_EQ(sums.n, rec.raw_x_dps.size());
  const double seconds = static_cast<double>(sums.n) / kRateHz;
  return evaluate_bias_capture(sums, seconds, {trim_x, trim_y, 0.0}, BiasNoise{});
}

protocol::Recording simulate(const calib::TurntableProfile& profile, std::uint64_t seed) {
  const auto params = calib::gyro_preset("stim300");
  EXPECT_TRUE(params.ok());
  auto rec = calib::simulate(profile, params.value(), kRateHz,
                             static_cast<std::size_t>(kSeconds * kRateHz), seed);
  EXPECT_TRUE(rec.ok()) << (rec.ok() ? "" : rec.error().message());
  return std::move(rec).value();
}

TEST(BiasCaptureTest, StaticStim300ResidualWithinThreeSigmaIn20SeededRuns) {
  const auto params = calib::gyro_preset("stim300").value();
  const double true_x = params.x.bias_dps;  // the simulated unit's turn-on bias
  const double true_y = params.y.bias_dps;
  double worst = 0.0;
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    const protocol::Recording rec = simulate(calib::TurntableProfile::same({}), seed);
    // An old trim in force: the capture measures through it.
    const BiasEstimate e = capture(rec, 0.005, -0.003);
    ASSERT_EQ(e.result, BiasCaptureResult::kDone)
        << "seed " << seed << " variance " << e.variance_dps2[0] << " allowed "
        << e.allowed_variance_dps2;
    EXPECT_EQ(e.samples, 2500U);
    for (const auto& [estimate, truth, u] : {std::tuple{e.bias_dps[0], true_x, e.u_dps[0]},
                                             std::tuple{e.bias_dps[1], true_y, e.u_dps[1]}}) {
      ASSERT_GT(u, 0.0);
      const double z = std::abs(estimate - truth) / u;
      worst = std::max(worst, z);
      EXPECT_LT(z, 3.0) << "seed " << seed << ": bias " << estimate << " +- " << u
                        << " deg/s, simulated " << truth;
    }
    // u = s / sqrt(n) matches the preset's white noise: N / sqrt(T) = 0.0025 / sqrt(5).
    EXPECT_NEAR(e.u_dps[0], 0.0025 / std::sqrt(kSeconds), 0.0025 / std::sqrt(kSeconds) * 0.1);
  }
  std::printf("worst residual of 20 runs x 2 axes: %.2f standard uncertainties\n", worst);
  ::testing::Test::RecordProperty("worst_residual_sigma", std::to_string(worst));
}

TEST(BiasCaptureTest, MovingRecordingIsRefused) {
  // The platform oscillates by 0.2 deg/s at 1 Hz (a servo hunting, a hand on the mount).
  const calib::TurntableProfile moving =
      calib::TurntableProfile::same(calib::RateProfile::sine(0.2, 1.0));
  const BiasEstimate e = capture(simulate(moving, 3));
  EXPECT_EQ(e.result, BiasCaptureResult::kRefusedMotion);
  EXPECT_GT(e.variance_dps2[0], e.allowed_variance_dps2);
  // The paper's moving recording (rate steps and sines), too.
  EXPECT_EQ(capture(simulate(calib::paper_moving_profile(), 4)).result,
            BiasCaptureResult::kRefusedMotion);
}

TEST(BiasCaptureTest, TooFewSamplesAndOutOfRange) {
  BiasSums none;
  none.capture_id = 1;
  EXPECT_EQ(evaluate_bias_capture(none, 5.0, {}, {}).result, BiasCaptureResult::kRefusedTooFew);
  BiasAccumulator acc;
  acc.start(2, 2);
  for (int i = 0; i < 100; ++i) acc.add(4.0 + (i % 2 ? 1e-4 : -1e-4), 0.0);
  const BiasEstimate far = evaluate_bias_capture(acc.sums(), 1.0, {}, {});
  EXPECT_EQ(far.result, BiasCaptureResult::kRefusedRange);  // 4 deg/s cannot be a trim
  EXPECT_NEAR(far.bias_dps[0], 4.0, 1e-12);
  acc.stop();
  acc.add(100.0, 100.0);  // stopped: not counted
  EXPECT_EQ(acc.sums().n, 100U);
}

}  // namespace
}  // namespace gyrogate::gateway
