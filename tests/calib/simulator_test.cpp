#include "calib/sim/simulator.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <sstream>

#include "calib/sim/gyro_presets.hpp"
#include "protocol/recording_csv.hpp"

namespace gyrogate::calib {
namespace {

GyroErrorParams paper_params() { return gyro_preset("paper").value(); }

protocol::Recording run(const TurntableProfile& profile, const GyroErrorParams& params,
                        std::size_t n, std::uint64_t seed, double fs = 2000.0) {
  Expected<protocol::Recording> recording = simulate(profile, params, fs, n, seed);
  EXPECT_TRUE(recording.ok()) << recording.error().message();
  return std::move(recording).value();
}

bool bit_identical(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && std::equal(a.begin(), a.end(), b.begin(), [](double x, double y) {
           return std::bit_cast<std::uint64_t>(x) == std::bit_cast<std::uint64_t>(y);
         });
}

double mean(const std::vector<double>& v, std::size_t from = 0) {
  double sum = 0.0;
  for (std::size_t i = from; i < v.size(); ++i) sum += v[i];
  return sum / static_cast<double>(v.size() - from);
}

TEST(Simulate, TimeStampsReferenceAndSizes) {
  const TurntableProfile profile{RateProfile::sine(2.0, 1.0), RateProfile::constant(-1.0)};
  const protocol::Recording r = run(profile, paper_params(), 1000, 1, 500.0);
  ASSERT_EQ(r.size(), 1000u);
  ASSERT_TRUE(r.has_reference);
  ASSERT_EQ(r.raw_x_dps.size(), 1000u);
  ASSERT_EQ(r.raw_y_dps.size(), 1000u);
  ASSERT_EQ(r.temp_degC.size(), 1000u);
  ASSERT_EQ(r.ref_x_dps.size(), 1000u);
  ASSERT_EQ(r.ref_y_dps.size(), 1000u);
  for (std::size_t k = 0; k < r.size(); ++k) {
    ASSERT_EQ(r.time_s[k], static_cast<double>(k) / 500.0);
    ASSERT_EQ(r.ref_x_dps[k], profile.rate_x_dps(r.time_s[k]));
    ASSERT_EQ(r.ref_y_dps[k], -1.0);
  }
  EXPECT_NEAR(r.ref_x_dps[125], 2.0, 1e-12);  // t = 0.25 s
}

TEST(Simulate, RawFollowsTheGyroModel) {
  GyroErrorParams params;  // a deterministic gyro: raw = 1.01 w + 0.002
  params.x.scale_factor_error = 0.01;
  params.x.bias_dps = 0.002;
  const protocol::Recording r =
      run(TurntableProfile::same(RateProfile::constant(-20.0)), params, 10, 3);
  for (std::size_t k = 0; k < r.size(); ++k) {
    EXPECT_NEAR(r.raw_x_dps[k], 1.01 * -20.0 + 0.002, 1e-12);
    EXPECT_EQ(r.raw_y_dps[k], -20.0);
    EXPECT_EQ(r.temp_degC[k], 25.0);
  }
}

TEST(Simulate, ThreeAxisGyroGivesAThreeAxisRecording) {
  GyroErrorParams params;  // deterministic: raw = (I + S + M) w
  params.has_z = true;
  params.z.scale_factor_error = 0.02;
  params.z.bias_dps = -0.1;
  params.misalignment[2][0] = 1e-3;
  params.misalignment[0][2] = -2e-3;
  const TurntableProfile profile{RateProfile::constant(10.0), RateProfile::constant(-5.0),
                                 RateProfile::sine(3.0, 1.0)};
  const protocol::Recording r = run(profile, params, 1000, 4, 500.0);
  ASSERT_TRUE(r.has_z);
  EXPECT_EQ(r.axis_count(), 3u);
  ASSERT_EQ(r.raw_z_dps.size(), 1000u);
  ASSERT_EQ(r.ref_z_dps.size(), 1000u);
  for (std::size_t k = 0; k < r.size(); ++k) {
    const double wz = profile.rate_z_dps(r.time_s[k]);
    ASSERT_EQ(r.ref_z_dps[k], wz);
    ASSERT_NEAR(r.raw_z_dps[k], 1e-3 * 10.0 + 1.02 * wz - 0.1, 1e-12) << k;
    ASSERT_NEAR(r.raw_x_dps[k], 10.0 - 2e-3 * wz, 1e-12) << k;
    ASSERT_EQ(r.raw_y_dps[k], -5.0);
  }
  EXPECT_NEAR(r.ref_z_dps[125], 3.0, 1e-12);
  // Written and read back as a three-axis CSV.
  std::stringstream text;
  ASSERT_FALSE(protocol::write_recording(text, r, "xyz.csv").has_value());
  EXPECT_EQ(text.str().substr(0, protocol::kRecordingHeaderXyz.size()),
            protocol::kRecordingHeaderXyz);
  const protocol::RecordingReadResult back = protocol::read_recording(text, "xyz.csv");
  ASSERT_TRUE(back.ok()) << back.error().message();
  EXPECT_TRUE(bit_identical(back.value().raw_z_dps, r.raw_z_dps));
  EXPECT_TRUE(bit_identical(back.value().ref_z_dps, r.ref_z_dps));
}

TEST(Simulate, PresetsWithThreeAxesRecordZAndThePaperTwo) {
  const TurntableProfile profile = TurntableProfile::same(RateProfile::constant(-20.0));
  for (const char* name : {"stim300", "mpu6000"}) {
    const protocol::Recording r = run(profile, gyro_preset(name).value(), 2000, 1);
    EXPECT_TRUE(r.has_z) << name;
    ASSERT_EQ(r.raw_z_dps.size(), 2000u) << name;
    // About -20 deg/s, the errors of the preset's z: far from 0 or the other axes' copy.
    EXPECT_NEAR(mean(r.raw_z_dps), -20.0, 1.0) << name;
    EXPECT_FALSE(bit_identical(r.raw_z_dps, r.raw_x_dps)) << name;
  }
  const protocol::Recording paper = run(profile, paper_params(), 100, 1);
  EXPECT_FALSE(paper.has_z);
  EXPECT_TRUE(paper.raw_z_dps.empty());
  EXPECT_TRUE(paper.ref_z_dps.empty());
}

TEST(Simulate, SameSeedIdenticalDifferentSeedDifferent) {
  const TurntableProfile profile = paper_moving_profile();
  const GyroErrorParams params = gyro_preset("mpu6000").value();
  const protocol::Recording a = run(profile, params, 5000, 99);
  const protocol::Recording b = run(profile, params, 5000, 99);
  const protocol::Recording c = run(profile, params, 5000, 100);
  EXPECT_TRUE(bit_identical(a.raw_x_dps, b.raw_x_dps));
  EXPECT_TRUE(bit_identical(a.raw_y_dps, b.raw_y_dps));
  EXPECT_TRUE(bit_identical(a.temp_degC, b.temp_degC));
  EXPECT_FALSE(bit_identical(a.raw_x_dps, c.raw_x_dps));
  EXPECT_FALSE(bit_identical(a.raw_y_dps, c.raw_y_dps));
  EXPECT_TRUE(bit_identical(a.ref_x_dps, c.ref_x_dps));  // the reference does not depend on it
}

TEST(Simulate, RefusesInvalidInput) {
  const TurntableProfile bad_profile{RateProfile(), RateProfile::steps({{0.0, 1.0}})};
  Expected<protocol::Recording> r = simulate(bad_profile, paper_params(), 2000.0, 10, 1);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().where, "profile.y.steps[0].duration_s");

  GyroErrorParams bad_params;
  bad_params.x.rrw_dps_per_sqrt_s = -1.0;
  r = simulate(TurntableProfile{}, bad_params, 2000.0, 10, 1);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().where, "x.rrw_dps_per_sqrt_s");

  r = simulate(TurntableProfile{}, paper_params(), -2000.0, 10, 1);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().where, "sample_rate_hz");
}

TEST(Simulate, RecordingSurvivesTheCsvFormatBitExact) {
  const protocol::Recording r = run(paper_moving_profile(), paper_params(), 3000, 5);
  std::stringstream text;
  ASSERT_FALSE(protocol::write_recording(text, r, "sim.csv").has_value());
  const protocol::RecordingReadResult back = protocol::read_recording(text, "sim.csv");
  ASSERT_TRUE(back.ok()) << back.error().message();
  EXPECT_TRUE(bit_identical(back.value().time_s, r.time_s));
  EXPECT_TRUE(bit_identical(back.value().raw_x_dps, r.raw_x_dps));
  EXPECT_TRUE(bit_identical(back.value().raw_y_dps, r.raw_y_dps));
  EXPECT_TRUE(bit_identical(back.value().ref_y_dps, r.ref_y_dps));
}

TEST(PaperScenario, NamesSizesTrainingSplitsAndReferences) {
  const std::vector<ScenarioRecording> scenario = paper_scenario(2024);
  ASSERT_EQ(scenario.size(), 5u);
  const struct {
    const char* name;
    std::size_t size;
    std::size_t training;
    double rate_dps;
  } expected[] = {{"rate_0", 100 + 20000, 100, 0.0},
                  {"rate_m1", 100 + 19900, 100, -1.0},
                  {"rate_m20", 100 + 2201, 100, -20.0}};
  for (std::size_t i = 0; i < 3; ++i) {
    const ScenarioRecording& s = scenario[i];
    EXPECT_EQ(s.name, expected[i].name);
    EXPECT_EQ(s.training_samples, expected[i].training);
    ASSERT_EQ(s.recording.size(), expected[i].size) << s.name;
    ASSERT_TRUE(s.recording.has_reference);
    for (std::size_t k = 0; k < s.recording.size(); ++k) {
      ASSERT_EQ(s.recording.ref_x_dps[k], expected[i].rate_dps);
      ASSERT_EQ(s.recording.ref_y_dps[k], expected[i].rate_dps);
    }
    EXPECT_EQ(s.recording.time_s.front(), 0.0);
    EXPECT_EQ(s.recording.time_s[1], 1.0 / 2000.0);
  }
  const ScenarioRecording& moving = scenario[3];
  EXPECT_EQ(moving.name, "moving");
  EXPECT_EQ(moving.training_samples, 0u);
  ASSERT_EQ(moving.recording.size(), 20000u);
  const auto [lo, hi] =
      std::minmax_element(moving.recording.ref_x_dps.begin(), moving.recording.ref_x_dps.end());
  EXPECT_GE(*lo, -20.0 - 1e-9);
  EXPECT_LE(*hi, 1.0 + 1e-9);
  EXPECT_LT(*lo, -19.0);  // it does reach the -20 deg/s region
  EXPECT_FALSE(bit_identical(moving.recording.ref_x_dps, moving.recording.ref_y_dps));
  const ScenarioRecording& sweep = scenario[4];
  EXPECT_EQ(sweep.name, "sweep");
  ASSERT_EQ(sweep.recording.size(), kCalibrationSweepSamples);
  EXPECT_EQ(sweep.training_samples, kCalibrationSweepSamples);
  const auto [slo, shi] =
      std::minmax_element(sweep.recording.ref_x_dps.begin(), sweep.recording.ref_x_dps.end());
  EXPECT_LT(*slo, -25.0);  // covers the moving profile's range and beyond
  EXPECT_GT(*shi, 5.0);
  EXPECT_NEAR(calibration_sweep_profile().x.rate_dps(0.2),
              -25.0 + 3.0 * std::sin(0.0) + std::sin(2 * M_PI * 3.0 * 0.2), 3.0);
}

TEST(PaperScenario, DeterministicFromTheSeedWithIndependentRecordings) {
  const std::vector<ScenarioRecording> a = paper_scenario(7);
  const std::vector<ScenarioRecording> b = paper_scenario(7);
  const std::vector<ScenarioRecording> c = paper_scenario(8);
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_TRUE(bit_identical(a[i].recording.raw_x_dps, b[i].recording.raw_x_dps)) << i;
    EXPECT_TRUE(bit_identical(a[i].recording.raw_y_dps, b[i].recording.raw_y_dps)) << i;
    EXPECT_FALSE(bit_identical(a[i].recording.raw_x_dps, c[i].recording.raw_x_dps)) << i;
  }
  // Each recording is its own run with its own sub-seed: recording i equals simulate() with
  // derive_seed(seed, i).
  const protocol::Recording rate_m1 = run(TurntableProfile::same(RateProfile::constant(-1.0)),
                                          paper_params(), 20000, derive_seed(7, 1));
  EXPECT_TRUE(bit_identical(a[1].recording.raw_x_dps, rate_m1.raw_x_dps));
}

TEST(PaperScenario, ErrorLevelsMatchTheTable1Reasoning) {
  const std::vector<ScenarioRecording> scenario = paper_scenario(11);
  // rate_0: raw - ref is bias + white noise of ~2.4e-3 deg/s.
  const protocol::Recording& r0 = scenario[0].recording;
  std::vector<double> error_x;
  for (std::size_t k = 0; k < r0.size(); ++k) error_x.push_back(r0.raw_x_dps[k] - r0.ref_x_dps[k]);
  const double m = mean(error_x);
  double squares = 0.0;
  for (double e : error_x) squares += (e - m) * (e - m);
  const double stddev = std::sqrt(squares / static_cast<double>(error_x.size() - 1));
  EXPECT_NEAR(stddev, 2.4e-3, 0.05 * 2.4e-3);
  EXPECT_NEAR(m, 3.5e-3, 1e-4);
  // rate_m20: the uncompensated error is about -0.72 deg/s on x, -0.62 deg/s on y.
  const protocol::Recording& r20 = scenario[2].recording;
  EXPECT_NEAR(mean(r20.raw_x_dps) - -20.0, -0.7165, 2e-3);
  EXPECT_NEAR(mean(r20.raw_y_dps) - -20.0, -0.6225, 2e-3);
  // rate_m1: about -0.023 deg/s on x.
  EXPECT_NEAR(mean(scenario[1].recording.raw_x_dps) - -1.0, -0.023, 1e-3);
}

// FNV-1a over the bit patterns of every column of every recording of the paper scenario: the
// paper preset's recordings stay bit-identical across changes of the simulator (Table 1 depends
// on them). The value was computed with the simulator as it was before issue 15's additions
// (temperature coefficients, bandwidth, floor columns).
std::uint64_t paper_scenario_hash(std::uint64_t seed) {
  std::uint64_t hash = 1469598103934665603ull;
  const auto mix = [&hash](const std::vector<double>& column) {
    for (const double v : column) {
      std::uint64_t bits = std::bit_cast<std::uint64_t>(v);
      for (int i = 0; i < 8; ++i) {
        hash ^= bits & 0xffu;
        hash *= 1099511628211ull;
        bits >>= 8;
      }
    }
  };
  for (const ScenarioRecording& s : paper_scenario(seed)) {
    const protocol::Recording& r = s.recording;
    for (const auto* column :
         {&r.time_s, &r.raw_x_dps, &r.raw_y_dps, &r.temp_degC, &r.ref_x_dps, &r.ref_y_dps}) {
      mix(*column);
    }
  }
  return hash;
}

TEST(PaperScenario, RecordingsBitIdenticalToBeforeIssue15) {
  EXPECT_EQ(paper_scenario_hash(1), 12406785242325805095ull);
  EXPECT_EQ(paper_scenario_hash(11), 7396579340961333638ull);
  const std::vector<ScenarioRecording> scenario = paper_scenario(1);
  EXPECT_EQ(std::bit_cast<std::uint64_t>(scenario[3].recording.raw_x_dps[12345]),
            13848445262185365504ull);
}

}  // namespace
}  // namespace gyrogate::calib
