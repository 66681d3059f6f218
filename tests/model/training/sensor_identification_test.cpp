#include "model/training/sensor_identification.hpp"

#include <cmath>
#include <numbers>
#include <vector>

#include <gtest/gtest.h>

#include "tests/model/test_data.hpp"

namespace gyrogate::model::training {
namespace {

constexpr double kRateHz = 2000.0;

// A chirp 0.5 -> 40 Hz of 20 deg/s (what a calibration run's chirps reach) through `sensor`,
// plus white noise.
struct ChirpRun {
  std::vector<double> raw, desired;
  ChirpRun(const SensorDynamics& sensor, double noise_dps, std::uint64_t seed,
           int samples = 60'000) {
    testing::Gaussian g(seed);
    const Biquad q = sensor.biquad();
    const double duration_s = samples / kRateHz;
    double x1 = 0, x2 = 0, y1 = 0, y2 = 0;
    for (int n = 0; n < samples; ++n) {
      const double t = n / kRateHz;
      const double phase = 0.5 * t + 0.5 * (40.0 - 0.5) / duration_s * t * t;
      const double u = 20.0 * std::sin(2.0 * std::numbers::pi * phase);
      const double y = q.b0 * u + q.b1 * x1 + q.b2 * x2 - q.a1 * y1 - q.a2 * y2;
      x2 = x1;
      x1 = u;
      y2 = y1;
      y1 = y;
      desired.push_back(u);
      raw.push_back(y + noise_dps * g());
    }
  }
  std::vector<LeadFitSeries> series() const {
    LeadFitSeries s;
    s.raw_dps[0] = raw;
    s.desired_dps[0] = desired;
    s.end = raw.size();
    return {s};
  }
};

TEST(SensorIdentification, FindsTheOrderAndCutoffOfTheSimulatorsPresets) {
  // The STIM300's 262 Hz and the MPU-6000's 256 Hz second-order filters, with their noise at
  // 2 kHz; and a first-order 100 Hz sensor.
  for (const auto& [truth, noise] : {std::pair{SensorDynamics{2, 262.0, kRateHz}, 0.1},
                                     std::pair{SensorDynamics{2, 256.0, kRateHz}, 0.2},
                                     std::pair{SensorDynamics{1, 100.0, kRateHz}, 0.1}}) {
    const ChirpRun run(truth, noise, 1);
    auto id = identify_sensor(run.series(), 1, kRateHz);
    ASSERT_TRUE(id.ok()) << id.error().message();
    const SensorDynamics& found = id.value().sensor[0];
    EXPECT_EQ(found.order, truth.order) << truth.cutoff_hz;
    EXPECT_NEAR(found.cutoff_hz, truth.cutoff_hz, 0.03 * truth.cutoff_hz);
    EXPECT_DOUBLE_EQ(found.sample_rate_hz, kRateHz);
    EXPECT_LT(id.value().mse_chosen_dps2[0], 1.1 * noise * noise);
    EXPECT_GT(id.value().mse_none_dps2[0], 2.0 * id.value().mse_chosen_dps2[0]);
  }
}

TEST(SensorIdentification, ASensorWithoutLagHasNone) {
  const ChirpRun run(SensorDynamics{}, 0.1, 2);
  auto id = identify_sensor(run.series(), 1, kRateHz);
  ASSERT_TRUE(id.ok()) << id.error().message();
  EXPECT_TRUE(id.value().sensor[0].none());
}

TEST(SensorIdentification, ErrorsNameTheOption) {
  const ChirpRun run(SensorDynamics{}, 0.1, 3, 1000);
  EXPECT_EQ(identify_sensor(run.series(), 4, kRateHz).error().where, "axes");
  EXPECT_EQ(identify_sensor(run.series(), 1, 0.0).error().where, "sample_rate_hz");
  std::vector<LeadFitSeries> s = run.series();
  s[0].end = 0;
  EXPECT_EQ(identify_sensor(s, 1, kRateHz).error().where, "series");
}

}  // namespace
}  // namespace gyrogate::model::training
