#include "calib/sim/simulation_plan.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <string>

#include "calib/sim/gyro_presets.hpp"
#include "calib/sim/profile_toml.hpp"

namespace gyrogate::calib {
namespace {

constexpr const char* kPlan = R"(# two segments
[[segment]]
duration_s = 1.0
x = { kind = "sine", amplitude_dps = 50.0, frequency_hz = 1.0 }
y = -20.0
temperature_degC = 40.0

[[segment]]
duration_s = 0.5
z = { kind = "sequence", segments = [
  { duration_s = 0.25, profile = { kind = "ramp", start_dps = 0.0, end_dps = 10.0, duration_s = 0.25 } },
  { duration_s = 0.25, profile = { kind = "steps", steps = [ { duration_s = 0.1, rate_dps = 3.0 } ] } } ] }
temperature = { kind = "ramp", from_degC = 5.0, to_degC = 45.0, degC_per_min = 2400.0 }
)";

TEST(SimulationPlan, ParsesSegmentsProfilesAndTemperatures) {
  Expected<SimulationPlan> plan = parse_simulation_plan(kPlan, "plan.toml", 25.0);
  ASSERT_TRUE(plan.ok()) << plan.error().message();
  ASSERT_EQ(plan.value().segments.size(), 2u);
  const SimulationSegment& a = plan.value().segments[0];
  EXPECT_EQ(a.duration_s, 1.0);
  EXPECT_NEAR(a.rates.rate_x_dps(0.25), 50.0, 1e-12);
  EXPECT_EQ(a.rates.rate_y_dps(0.7), -20.0);
  EXPECT_EQ(a.rates.rate_z_dps(0.7), 0.0);  // z not given: at rest
  EXPECT_EQ(a.temperature.at(0.3), 40.0);
  const SimulationSegment& b = plan.value().segments[1];
  EXPECT_DOUBLE_EQ(b.rates.rate_z_dps(0.125), 5.0);  // half-way up the ramp
  EXPECT_EQ(b.rates.rate_z_dps(0.3), 3.0);
  EXPECT_DOUBLE_EQ(b.temperature.at(0.5), 25.0);  // 40 degC/s: half of 5 -> 45 after 0.5 s
}

// Issue 23's held-out dynamics in a user's plan: instant rate steps (shocks) and a 200 Hz
// vibration sine, through the documented kinds (docs/formats.md).
TEST(SimulationPlan, ExpressesShocksAndVibrationAt200Hz) {
  constexpr const char* kShocks = R"([[segment]]
duration_s = 1.2
x = { kind = "steps", steps = [ { duration_s = 0.3, rate_dps = 0.0 },
      { duration_s = 0.3, rate_dps = 24.0 }, { duration_s = 0.3, rate_dps = -8.0 },
      { duration_s = 0.3, rate_dps = 17.0 } ] }
y = { kind = "sine", amplitude_dps = 3.0, frequency_hz = 200.0 }
z = { kind = "sum", parts = [ { kind = "sine", amplitude_dps = 1.0, frequency_hz = 120.0 },
      { kind = "sine", amplitude_dps = 1.0, frequency_hz = 250.0, phase_rad = 1.5707963267948966 } ] }
)";
  Expected<SimulationPlan> plan = parse_simulation_plan(kShocks, "shocks.toml", 25.0);
  ASSERT_TRUE(plan.ok()) << plan.error().message();
  Expected<protocol::Recording> run =
      simulate_plan(plan.value(), gyro_preset("stim300").value(), 2000.0, 5);
  ASSERT_TRUE(run.ok()) << run.error().message();
  const protocol::Recording& r = run.value();
  ASSERT_EQ(r.size(), 2400u);
  // The reference jumps from one sample to the next: no ramp at the table's acceleration.
  EXPECT_EQ(r.ref_x_dps[599], 0.0);
  EXPECT_EQ(r.ref_x_dps[600], 24.0);
  EXPECT_EQ(r.ref_x_dps[1199], 24.0);
  EXPECT_EQ(r.ref_x_dps[1200], -8.0);
  EXPECT_EQ(r.ref_x_dps[2399], 17.0);
  // 200 Hz at 2 kHz: ten samples a period, each the sine at its time.
  EXPECT_NEAR(r.ref_y_dps[0], 0.0, 1e-12);
  EXPECT_NEAR(r.ref_y_dps[1001], 3.0 * std::sin(2.0 * std::numbers::pi * 200.0 * 1001 / 2000.0),
              1e-9);
  EXPECT_NEAR(r.ref_z_dps[0], 1.0, 1e-12);  // the 250 Hz part's peak
}

TEST(SimulationPlan, SimulatedRunFollowsTheSegmentsInTheirOwnTime) {
  const SimulationPlan plan = parse_simulation_plan(kPlan, "plan.toml", 25.0).value();
  Expected<protocol::Recording> run =
      simulate_plan(plan, gyro_preset("mpu6000").value(), 2000.0, 3);
  ASSERT_TRUE(run.ok()) << run.error().message();
  const protocol::Recording& r = run.value();
  ASSERT_EQ(r.size(), 3000u);
  EXPECT_TRUE(r.has_floor);
  EXPECT_EQ(r.temp_degC[1999], 40.0);
  EXPECT_EQ(r.ref_y_dps[1999], -20.0);
  EXPECT_EQ(r.temp_degC[2000], 5.0);  // the second segment starts at its own t = 0
  EXPECT_EQ(r.ref_y_dps[2000], 0.0);
  EXPECT_DOUBLE_EQ(r.ref_z_dps[2250], 5.0);
  EXPECT_DOUBLE_EQ(r.temp_degC[2999], 5.0 + 40.0 * 999.0 / 2000.0);
}

struct BadPlan {
  const char* text;
  const char* where;  // the expected start of Error::where
};

TEST(SimulationPlan, ErrorsNameTheFileLineColumnAndKey) {
  const BadPlan cases[] = {
      {"[[segment]]\nduration_s = 1\nx = { kind = \"sine\", amplitude_dps = 1 frequency_hz = 2 }\n",
       "plan.toml:3:"},  // TOML syntax
      {"[[segment]]\nduration_s = 1\nx = { kind = \"sine\", amplitude_dps = 1, frequency_hz = -2 "
       "}\n",
       "plan.toml:3:56: segment[1].x.frequency_hz"},
      {"[[segment]]\nduration_s = 1\n[[segment]]\nx = 1.0\n",
       "plan.toml:3:1: segment[2].duration_s"},
      {"[[segment]]\nduration_s = 1\nspeed = 3\n", "plan.toml:3:9: segment[1].speed"},
      {"[[segment]]\nduration_s = 0\n", "plan.toml:2:14: segment[1].duration_s"},
      {"[[segment]]\nduration_s = 1\nx = { kind = \"wobble\" }\n",
       "plan.toml:3:14: segment[1].x.kind"},
      {"[[segment]]\nduration_s = 1\ntemperature = { kind = \"ramp\", from_degC = 5, to_degC = 45 "
       "}\n",
       "plan.toml:3:15: segment[1].temperature.degC_per_min"},
      {"[[segment]]\nduration_s = 1\ntemperature_degC = 20\ntemperature = 30\n",
       "plan.toml:3:20: segment[1].temperature"},  // the keys in name order
      {"settle_s = 2\n[[segment]]\nduration_s = 1\n", "plan.toml:1:12: settle_s"},
      {"", "plan.toml"},
      // A misspelt key is named as unknown, not as the required one it should have been.
      {"[[segment]]\nduration_s = 1\nx = { kind = \"sine\", amplitude_dps = 1, frequncy_hz = 2 }\n",
       "plan.toml:3:55: segment[1].x.frequncy_hz"},
      {"[[segment]]\nduration_s = 1\nx = { kind = \"steps\", steps = [ { kind = \"a\", duration_s "
       "= 1, "
       "rate_dps = 2 } ] }\n",
       "plan.toml:3:42: segment[1].x.steps[0].kind"},
  };
  for (const BadPlan& c : cases) {
    Expected<SimulationPlan> plan = parse_simulation_plan(c.text, "plan.toml", 25.0);
    ASSERT_FALSE(plan.ok()) << c.text;
    EXPECT_EQ(plan.error().where.rfind(c.where, 0), 0u)
        << c.text << "\ngot: " << plan.error().message();
  }
}

TEST(ProfileText, CommandLineValuesWithColumnsOfTheText) {
  Expected<RateProfile> constant = parse_rate_profile_text("-20", "--profile-x");
  ASSERT_TRUE(constant.ok());
  EXPECT_EQ(constant.value().rate_dps(3.0), -20.0);
  Expected<RateProfile> bad =
      parse_rate_profile_text("{kind = \"chirp\", amplitude_dps = 1}", "--profile-y");
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.error().where, "--profile-y:1: --profile-y.start_frequency_hz");
  EXPECT_EQ(bad.error().what, "is missing");
  Expected<TemperatureProfile> warm = parse_temperature_text(
      "{kind = \"self_heating\", start_degC = 20, rise_degC = 8, time_constant_s = 60}",
      "--temperature");
  ASSERT_TRUE(warm.ok());
  EXPECT_NEAR(warm.value().at(60.0), 28.0 - 8.0 * std::exp(-1.0), 1e-12);
}

}  // namespace
}  // namespace gyrogate::calib
