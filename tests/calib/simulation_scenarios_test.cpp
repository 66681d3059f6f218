#include "calib/sim/simulation_scenarios.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "calib/sim/gyro_presets.hpp"

namespace gyrogate::calib {
namespace {

TEST(CalibrationScenario, EachAxisAloneBothSignsFullRangeThreeTemperaturesAndARamp) {
  const double range = 160.0;
  const SimulationPlan plan = calibration_plan(range, 25.0);
  ASSERT_TRUE(plan.validate().ok());
  EXPECT_NEAR(plan.duration_s(), 151.3, 1e-9);
  std::set<double> temperatures;
  // Per axis: the constant rates seen while the other two axes are at rest.
  std::set<double> alone[3];
  for (const SimulationSegment& s : plan.segments) {
    temperatures.insert(s.temperature.at(0.0));
    const double mid = 0.5 * s.duration_s;
    const double w[3] = {s.rates.rate_x_dps(mid), s.rates.rate_y_dps(mid), s.rates.rate_z_dps(mid)};
    for (int a = 0; a < 3; ++a) {
      const bool others_still = w[(a + 1) % 3] == 0.0 && w[(a + 2) % 3] == 0.0;
      // A level: the rate at the end of its dwell equals the mid-dwell rate (after the ramp).
      const double end = s.duration_s - 1e-9;
      const double at_end[3] = {s.rates.rate_x_dps(end), s.rates.rate_y_dps(end),
                                s.rates.rate_z_dps(end)};
      if (others_still && w[a] != 0.0 && at_end[a] == w[a] && s.duration_s == 0.3) {
        alone[a].insert(w[a]);
      }
    }
  }
  for (int a = 0; a < 3; ++a) {
    EXPECT_EQ(alone[a].size(), 12u) << a;  // 6 levels, both signs
    EXPECT_EQ(*alone[a].begin(), -range) << a;
    EXPECT_EQ(*alone[a].rbegin(), range) << a;
  }
  EXPECT_EQ(temperatures, (std::set<double>{5.0, 25.0, 45.0}));
  // No instant change of rate: each segment starts where the one before ended (the levels change
  // in ramps at the table's acceleration, the chirps and sines end at 0).
  for (std::size_t i = 1; i < plan.segments.size(); ++i) {
    const SimulationSegment& before = plan.segments[i - 1];
    const SimulationSegment& after = plan.segments[i];
    const double end = before.duration_s - 1e-6;
    EXPECT_NEAR(before.rates.rate_x_dps(end), after.rates.rate_x_dps(0.0), 0.05) << i;
    EXPECT_NEAR(before.rates.rate_y_dps(end), after.rates.rate_y_dps(0.0), 0.05) << i;
    EXPECT_NEAR(before.rates.rate_z_dps(end), after.rates.rate_z_dps(0.0), 0.05) << i;
  }
  // A level's ramp: from 0.8 R to R (x, the first temperature) at the table's acceleration.
  const SimulationSegment& to_full = plan.segments[6];
  EXPECT_EQ(to_full.rates.rate_x_dps(0.0), 0.8 * range);
  EXPECT_NEAR(to_full.rates.rate_x_dps(0.004), 0.8 * range + kTableAccelerationDps2 * 0.004, 1e-9);
  EXPECT_EQ(to_full.rates.rate_x_dps(0.2), range);
  const SimulationSegment& last = plan.segments.back();
  EXPECT_EQ(last.rates.rate_x_dps(10.0), 0.0);
  EXPECT_EQ(last.temperature.at(0.0), 45.0);  // the cool-down
  EXPECT_EQ(last.temperature.at(last.duration_s), 5.0);
}

TEST(HeldOutScenarios, NamesPlansAndWhatEachMeans) {
  const double range = 200.0;
  const TemperatureProfile ambient = TemperatureProfile::constant(25.0);
  ASSERT_EQ(held_out_scenario_names().size(), 19u);
  EXPECT_EQ(held_out_index("heldout-thermal-ramp"), 8);  // the first nine keep their sub-seeds
  EXPECT_EQ(held_out_index("heldout-broadband"), 13);
  for (std::string_view name : held_out_scenario_names()) {
    Expected<SimulationPlan> plan = held_out_plan(name, range, 25.0, ambient);
    ASSERT_TRUE(plan.ok()) << name;
    EXPECT_TRUE(plan.value().validate().ok()) << name;
    EXPECT_EQ(held_out_index(name),
              std::find(held_out_scenario_names().begin(), held_out_scenario_names().end(), name) -
                  held_out_scenario_names().begin());
  }
  const TurntableProfile outside =
      held_out_plan("heldout-outside-range", range, 25.0, ambient).value().segments[0].rates;
  EXPECT_EQ(outside.rate_x_dps(1.0), 300.0);
  EXPECT_EQ(outside.rate_y_dps(1.0), -300.0);
  const TurntableProfile one =
      held_out_plan("heldout-one-axis", range, 25.0, ambient).value().segments[0].rates;
  for (double t = 0.0; t < 10.0; t += 0.37) {
    EXPECT_EQ(one.rate_y_dps(t), 0.0);
    EXPECT_EQ(one.rate_z_dps(t), 0.0);
  }
  const TurntableProfile ten =
      held_out_plan("heldout-sine-10hz", range, 25.0, ambient).value().segments[0].rates;
  EXPECT_NEAR(ten.rate_x_dps(0.025), 20.0, 1e-9);  // 0.1 R at a quarter period
  const SimulationSegment thermal =
      held_out_plan("heldout-thermal-ramp", range, 25.0, ambient).value().segments[0];
  EXPECT_EQ(thermal.temperature.at(thermal.duration_s) - thermal.temperature.at(0.0), 40.0);
  EXPECT_EQ(thermal.rates.rate_x_dps(5.0), 0.0);
  Expected<SimulationPlan> unknown = held_out_plan("heldout-nope", range, 25.0, ambient);
  ASSERT_FALSE(unknown.ok());
  EXPECT_EQ(unknown.error().where, "--scenario");
  EXPECT_EQ(held_out_index("calibration"), -1);
}

TEST(HeldOutScenarios, ShocksAreInstantStepsHeldLongEnoughOnEveryAxis) {
  const TemperatureProfile ambient = TemperatureProfile::constant(25.0);
  const TurntableProfile r =
      held_out_plan("heldout-shocks", 160.0, 25.0, ambient).value().segments[0].rates;
  // x: 0 until 0.4 s, then 24, 8, 17, -24 deg/s; the jump is instant (no table ramp).
  EXPECT_EQ(r.rate_x_dps(0.2), 0.0);
  EXPECT_EQ(r.rate_x_dps(0.4 - 1e-9), 0.0);
  EXPECT_EQ(r.rate_x_dps(0.4 + 1e-9), 24.0);
  EXPECT_EQ(r.rate_x_dps(1.0), 8.0);
  EXPECT_EQ(r.rate_x_dps(1.4), 17.0);
  EXPECT_EQ(r.rate_x_dps(1.8), -24.0);
  // y: the order rotated by 8 (12, -12, ...), jumping 0.4 / 3 s after x.
  EXPECT_EQ(r.rate_y_dps(0.5), 12.0);
  EXPECT_EQ(r.rate_y_dps(0.55), -12.0);
  EXPECT_EQ(r.rate_z_dps(0.6), -17.0);  // rotated by 16, first jump at 0.4 + 0.8 / 3 s
  EXPECT_EQ(r.rate_z_dps(0.7), 8.0);
  // Per axis, sampled at 2 kHz: every level held >= 0.2 s, jumps of both signs, a jump from
  // rest to 24 deg/s, and the levels of issue 23 (24, 8, 17 deg/s) of both signs.
  const RateProfile* axes[3] = {&r.x, &r.y, &r.z};
  for (int a = 0; a < 3; ++a) {
    std::vector<std::pair<double, double>> levels;  // (start_s, rate)
    for (int i = 0; i < 20000; ++i) {
      const double t = i / 2000.0;
      const double w = axes[a]->rate_dps(t);
      if (levels.empty() || levels.back().second != w) levels.push_back({t, w});
    }
    ASSERT_GE(levels.size(), 20u) << a;
    int up = 0, down = 0;
    std::set<double> from_rest, seen;
    for (std::size_t i = 1; i < levels.size(); ++i) {
      if (i + 1 < levels.size()) {
        EXPECT_GE(levels[i + 1].first - levels[i].first, 0.2 - 1e-9) << a << " " << i;
      }
      const double jump = levels[i].second - levels[i - 1].second;
      (jump > 0 ? up : down) += 1;
      if (levels[i - 1].second == 0.0) from_rest.insert(levels[i].second);
      seen.insert(levels[i].second);
    }
    EXPECT_GE(up, 8) << a;
    EXPECT_GE(down, 8) << a;
    EXPECT_TRUE(from_rest.count(24.0)) << a;
    for (const double level : {24.0, 8.0, 17.0, -24.0, -8.0, -17.0}) {
      EXPECT_TRUE(seen.count(level)) << a << " " << level;
    }
  }
}

TEST(HeldOutScenarios, VibrationSinesOfThreeDegreesPerSecondOnEveryAxis) {
  const TemperatureProfile ambient = TemperatureProfile::constant(25.0);
  for (const double hz : {60.0, 120.0, 200.0}) {
    const std::string name = "heldout-vibration-" + std::to_string(static_cast<int>(hz)) + "hz";
    const TurntableProfile r = held_out_plan(name, 200.0, 25.0, ambient).value().segments[0].rates;
    const double quarter_s = 0.25 / hz;
    EXPECT_NEAR(r.rate_x_dps(quarter_s), 3.0, 1e-9) << name;
    EXPECT_NEAR(r.rate_x_dps(3.0 + quarter_s), 3.0, 1e-9) << name;  // whole periods later
    EXPECT_NEAR(r.rate_x_dps(0.0), 0.0, 1e-12) << name;
    // y and z: the same sine, a third and two thirds of a period later.
    EXPECT_NEAR(r.rate_y_dps(quarter_s - 1.0 / (3.0 * hz)), 3.0, 1e-9) << name;
    EXPECT_NEAR(r.rate_z_dps(quarter_s - 2.0 / (3.0 * hz)), 3.0, 1e-9) << name;
  }
}

TEST(HeldOutScenarios, BroadbandHasNoEnergyAbove250HzAndThreeDegreesPerSecondRms) {
  for (const std::uint64_t seed : kBroadbandSeeds) {
    const std::vector<BroadbandComponent> c = broadband_components(seed);
    ASSERT_EQ(c.size(), 250u);
    EXPECT_EQ(c.front().frequency_hz, 1.0);
    EXPECT_EQ(c.back().frequency_hz, 250.0);
    for (const BroadbandComponent& k : c) {
      EXPECT_LE(k.frequency_hz, kBroadbandMaxHz);
      EXPECT_GE(k.phase_rad, 0.0);
      EXPECT_LT(k.phase_rad, 2.0 * std::numbers::pi);
    }
    EXPECT_EQ(broadband_components(seed)[17].phase_rad, c[17].phase_rad);  // deterministic
  }
  EXPECT_NE(broadband_components(kBroadbandSeeds[0])[0].phase_rad,
            broadband_components(kBroadbandSeeds[1])[0].phase_rad);
  // The profile of the recording, sampled at 2 kHz over its period of 1 s: a DFT of integer-Hz
  // bins. Below 250 Hz every bin carries the components' power, above it nothing.
  const TemperatureProfile ambient = TemperatureProfile::constant(25.0);
  const TurntableProfile r =
      held_out_plan("heldout-broadband", 200.0, 25.0, ambient).value().segments[0].rates;
  constexpr int n = 2000;
  std::vector<double> w(n);
  double square = 0.0;
  for (int i = 0; i < n; ++i) {
    w[i] = r.rate_y_dps(i / 2000.0);
    square += w[i] * w[i];
  }
  EXPECT_NEAR(std::sqrt(square / n), kBroadbandRmsDps, 1e-9);
  double in_band = 0.0, above = 0.0;
  for (int k = 1; k < n / 2; ++k) {
    double re = 0.0, im = 0.0;
    for (int i = 0; i < n; ++i) {
      const double angle = 2.0 * std::numbers::pi * k * i / n;
      re += w[i] * std::cos(angle);
      im -= w[i] * std::sin(angle);
    }
    const double power = (re * re + im * im) / (n * n);
    (k <= 250 ? in_band : above) += power;
    if (k <= 250) {  // one component of amplitude a: |X_k / n|^2 = a^2 / 4
      const double a = kBroadbandRmsDps * std::sqrt(2.0 / 250.0);
      EXPECT_NEAR(power, a * a / 4.0, 1e-9) << k;
    }
  }
  EXPECT_LT(above, 1e-18 * in_band);
}

TEST(PresetRanges, InsideTheFullScaleWithRoomForTheOutsideRecording) {
  EXPECT_EQ(gyro_preset_range_of_use_dps("mpu6000").value(), 160.0);
  EXPECT_LE(1.5 * gyro_preset_range_of_use_dps("mpu6000").value(), 250.0);  // FS_SEL = 0
  EXPECT_EQ(gyro_preset_range_of_use_dps("stim300").value(), 200.0);
  EXPECT_EQ(gyro_preset_range_of_use_dps("paper").value(), 25.0);
  EXPECT_FALSE(gyro_preset_range_of_use_dps("adxrs").ok());
}

}  // namespace
}  // namespace gyrogate::calib
