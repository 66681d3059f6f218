// The nonlinear and environmental error terms of calib/sim/gyro_error_model.hpp (issue 27), the
// specific force of calib/sim/specific_force.hpp, and the accelerometer columns of simulated
// recordings: values, not shapes.
#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <string>
#include <vector>

#include "calib/sim/gyro_error_model.hpp"
#include "calib/sim/gyro_presets.hpp"
#include "calib/sim/simulate_request.hpp"
#include "calib/sim/simulation_plan.hpp"
#include "calib/sim/simulation_scenarios.hpp"
#include "calib/sim/simulator.hpp"
#include "calib/sim/specific_force.hpp"

namespace gyrogate::calib {
namespace {

constexpr double kFs = 2000.0;

GyroErrorGenerator make(const GyroErrorParams& params, std::uint64_t seed = 5) {
  Expected<GyroErrorGenerator> created = GyroErrorGenerator::create(params, kFs, seed);
  EXPECT_TRUE(created.ok()) << created.error().message();
  return std::move(created).value();
}

SensorTruth truth(double wx, double wy, double wz, double temp_degC, Vector3 f) {
  SensorTruth t;
  t.rate_dps = {wx, wy, wz};
  t.temp_degC = temp_degC;
  t.specific_force_g = f;
  return t;
}

// A noiseless three-axis gyro with bias, scale, quadratic and coupling, and no new term.
GyroErrorParams linear_gyro() {
  GyroErrorParams p;
  p.has_z = true;
  p.x.bias_dps = 0.5;
  p.y.bias_dps = -0.25;
  p.z.bias_dps = 0.125;
  p.x.scale_factor_error = 0.01;
  p.y.nonlinearity_per_dps = 1e-5;
  p.misalignment[0][1] = 0.002;
  p.misalignment[2][0] = -0.003;
  return p;
}

TEST(SpecificForce, TiltsPutGravityOnTheDocumentedAxes) {
  EXPECT_EQ(TableTilt{}.up(), (Vector3{0.0, 0.0, 1.0}));
  EXPECT_EQ((TableTilt{{1.0, 0.0, 0.0}, 90.0}.up()), (Vector3{0.0, 1.0, 0.0}));
  EXPECT_EQ((TableTilt{{1.0, 0.0, 0.0}, -90.0}.up()), (Vector3{0.0, -1.0, 0.0}));
  EXPECT_EQ((TableTilt{{0.0, 1.0, 0.0}, 90.0}.up()), (Vector3{-1.0, 0.0, 0.0}));
  EXPECT_EQ((TableTilt{{0.0, 1.0, 0.0}, -90.0}.up()), (Vector3{1.0, 0.0, 0.0}));
  EXPECT_EQ((TableTilt{{1.0, 0.0, 0.0}, 180.0}.up()), (Vector3{0.0, 0.0, -1.0}));
  const Vector3 u = TableTilt{{1.0, 0.0, 0.0}, 30.0}.up();
  EXPECT_NEAR(u[1], 0.5, 1e-15);
  EXPECT_NEAR(u[2], std::sqrt(3.0) / 2.0, 1e-15);
  EXPECT_FALSE((TableTilt{{0.0, 0.0, 0.0}, 10.0}.validate().ok()));
}

TEST(SpecificForce, CentripetalAndTangentialAtAnOffset) {
  // About z at 180 deg/s (pi rad/s), 2 m along x, accelerating at 90 deg/s^2.
  const Vector3 f = rotation_specific_force_g({0.0, 0.0, 180.0}, {0.0, 0.0, 90.0}, {2.0, 0.0, 0.0});
  EXPECT_NEAR(f[0], -std::numbers::pi * std::numbers::pi * 2.0 / kStandardGravity, 1e-12);
  EXPECT_NEAR(f[1], 0.5 * std::numbers::pi * 2.0 / kStandardGravity, 1e-12);
  EXPECT_EQ(f[2], 0.0);
  EXPECT_EQ(rotation_specific_force_g({0.0, 0.0, 180.0}, {}, {}), (Vector3{0.0, 0.0, 0.0}));
  // The calibration's radius gives 3 g at the range of use.
  const double w = 160.0 * std::numbers::pi / 180.0;
  EXPECT_NEAR(w * w * centrifuge_radius_m(160.0) / kStandardGravity, 3.0, 1e-12);
}

TEST(SpecificForce, GravityTurnsAgainstTheRates) {
  // A quarter turn about x (+90 deg/s for 1 s): the up vector goes from z to y, as a tilt of
  // +90 deg about x.
  GravityDirection gravity;
  for (int k = 0; k < 2000; ++k) gravity.advance({90.0, 0.0, 0.0}, 1.0 / 2000.0);
  EXPECT_NEAR(gravity.up()[0], 0.0, 1e-12);
  EXPECT_NEAR(gravity.up()[1], 1.0, 1e-12);
  EXPECT_NEAR(gravity.up()[2], 0.0, 1e-12);
  // Turning about the up axis leaves it.
  GravityDirection level;
  for (int k = 0; k < 100; ++k) level.advance({0.0, 0.0, 150.0}, 1.0 / 2000.0);
  EXPECT_EQ(level.up(), (Vector3{0.0, 0.0, 1.0}));
}

TEST(SpecificForce, ShakerSine) {
  const LinearVibration v{2.0, 50.0, 0.0, {0.0, 3.0, 4.0}};
  const Vector3 peak = v.at(0.005);  // a quarter period
  EXPECT_NEAR(peak[0], 0.0, 1e-15);
  EXPECT_NEAR(peak[1], 2.0 * 0.6, 1e-12);
  EXPECT_NEAR(peak[2], 2.0 * 0.8, 1e-12);
  EXPECT_FALSE((LinearVibration{-1.0, 50.0, 0.0, {0.0, 0.0, 1.0}}.validate().ok()));
}

// With every new term 0 the raw values do not depend on the specific force and are those of
// next_with_temperature (bit for bit), for the linear gyro and for the presets stripped of the
// new terms (noise, quantisation and bandwidth on).
TEST(NonlinearTerms, ZeroTermsGiveBitIdenticalRawWhateverTheForce) {
  std::vector<GyroErrorParams> gyros = {linear_gyro()};
  for (const char* name : {"mpu6000", "stim300", "paper"}) {
    gyros.push_back(without_nonlinear_terms(gyro_preset(name).value()));
    EXPECT_FALSE(gyros.back().has_nonlinear_terms()) << name;
  }
  for (GyroErrorParams params : gyros) {
    GyroErrorGenerator a = make(params, 9);
    GyroErrorGenerator b = make(params, 9);
    for (int k = 0; k < 4000; ++k) {
      const double t = k / kFs;
      const double w = 100.0 * std::sin(2.0 * std::numbers::pi * 3.0 * t);
      const double temp = 20.0 + 10.0 * std::sin(t);
      const GyroSample sa = a.next_with_temperature(w, -0.5 * w, 0.25 * w, temp);
      const GyroSample sb =
          b.next_with(truth(w, -0.5 * w, 0.25 * w, temp, {std::sin(t), 2.0 * std::cos(t), 1.0}));
      ASSERT_EQ(std::bit_cast<std::uint64_t>(sa.raw_x_dps),
                std::bit_cast<std::uint64_t>(sb.raw_x_dps));
      ASSERT_EQ(std::bit_cast<std::uint64_t>(sa.raw_y_dps),
                std::bit_cast<std::uint64_t>(sb.raw_y_dps));
      ASSERT_EQ(std::bit_cast<std::uint64_t>(sa.raw_z_dps),
                std::bit_cast<std::uint64_t>(sb.raw_z_dps));
      ASSERT_EQ(sa.floor_x_dps, sb.floor_x_dps);
    }
  }
}

// The presets keep their linear terms: stripping the new ones leaves the rest as documented.
TEST(NonlinearTerms, PresetsCarryEveryTermAndStrippingKeepsTheLinearOnes) {
  for (const char* name : {"mpu6000", "stim300"}) {
    const GyroErrorParams full = gyro_preset(name).value();
    EXPECT_TRUE(full.has_nonlinear_terms()) << name;
    EXPECT_TRUE(full.accelerometer.present) << name;
    const GyroErrorParams linear = without_nonlinear_terms(full);
    EXPECT_EQ(linear.x.bias_dps, full.x.bias_dps);
    EXPECT_EQ(linear.z.scale_factor_error, full.z.scale_factor_error);
    EXPECT_EQ(linear.y.nonlinearity_per_dps, full.y.nonlinearity_per_dps);
    for (const NonlinearTerm term : kNonlinearTerms) {
      const NonlinearTerm kept[] = {term};
      EXPECT_TRUE(with_nonlinear_terms_only(full, kept).has_nonlinear_terms())
          << name << " " << nonlinear_term_name(term);
    }
  }
  EXPECT_FALSE(gyro_preset("paper").value().has_nonlinear_terms());
  EXPECT_FALSE(gyro_preset("paper").value().accelerometer.present);
  // MPU-6000 datasheet: 0.1 deg/s/g, the largest entry of each axis.
  const GyroErrorParams mpu = gyro_preset("mpu6000").value();
  for (const AxisErrorParams* axis : {&mpu.x, &mpu.y, &mpu.z}) {
    for (const double g : axis->g_sensitivity_dps_per_g) EXPECT_LE(std::abs(g), 0.1);
  }
  EXPECT_EQ(parse_nonlinear_term("cubic", "--errors").value(), NonlinearTerm::cubic);
  EXPECT_EQ(parse_nonlinear_term("cubics", "--errors").error().where, "--errors");
}

TEST(NonlinearTerms, GSensitivityAddsExactlyGDotF) {
  GyroErrorParams with = linear_gyro();
  with.x.g_sensitivity_dps_per_g = {0.1, -0.04, 0.06};
  with.y.g_sensitivity_dps_per_g = {0.0, 0.5, 0.0};
  GyroErrorGenerator a = make(linear_gyro());
  GyroErrorGenerator b = make(with);
  const Vector3 f = {0.5, -2.0, 1.0};
  for (int k = 0; k < 10; ++k) {
    const SensorTruth t = truth(10.0, -20.0, 5.0, 25.0, f);
    const GyroSample sa = a.next_with(t);
    const GyroSample sb = b.next_with(t);
    // G . f summed in axis order, added once to the sensed rate: exactly.
    const double g_dot_f = (0.1 * 0.5 + -0.04 * -2.0) + 0.06 * 1.0;
    EXPECT_EQ(sb.raw_x_dps, sa.raw_x_dps + g_dot_f);
    EXPECT_NEAR(g_dot_f, 0.19, 1e-15);
    EXPECT_EQ(sb.raw_y_dps, sa.raw_y_dps + -1.0);
    EXPECT_EQ(sb.raw_z_dps, sa.raw_z_dps);
  }
}

TEST(NonlinearTerms, RectificationScaleAsymmetryCubicAndTemperatureCurve) {
  GyroErrorParams p;  // a perfect two-axis gyro plus one term per check
  p.x.g2_sensitivity_dps_per_g2 = {0.0, 0.0, 0.02};
  GyroErrorGenerator g2 = make(p);
  EXPECT_DOUBLE_EQ(g2.next_with(truth(0.0, 0.0, 0.0, 25.0, {0.0, 0.0, 3.0})).raw_x_dps, 0.18);

  GyroErrorParams asym;
  asym.x.scale_asymmetry = 0.002;  // SF+ - SF- = 0.2 %
  GyroErrorGenerator ga = make(asym);
  EXPECT_DOUBLE_EQ(ga.next_with(truth(100.0, 0.0, 0.0, 25.0, {})).raw_x_dps, 100.1);
  EXPECT_DOUBLE_EQ(ga.next_with(truth(-100.0, 0.0, 0.0, 25.0, {})).raw_x_dps, -99.9);

  GyroErrorParams cubic;
  cubic.y.cubic_per_dps2 = -1e-8;
  GyroErrorGenerator gc = make(cubic);
  EXPECT_DOUBLE_EQ(gc.next_with(truth(0.0, 200.0, 0.0, 25.0, {})).raw_y_dps, 200.0 - 0.08);

  GyroErrorParams curve;
  curve.x.bias_temp_quadratic_dps_per_degC2 = 3e-4;
  curve.x.bias_temp_cubic_dps_per_degC3 = 1e-5;
  curve.reference_temp_degC = 25.0;
  GyroErrorGenerator gt = make(curve);
  // At 45 degC: 3e-4 * 400 + 1e-5 * 8000 = 0.12 + 0.08; at 5 degC: 0.12 - 0.08.
  EXPECT_NEAR(gt.next_with(truth(0.0, 0.0, 0.0, 45.0, {})).raw_x_dps, 0.2, 1e-15);
  EXPECT_NEAR(gt.next_with(truth(0.0, 0.0, 0.0, 5.0, {})).raw_x_dps, 0.04, 1e-15);
}

TEST(NonlinearTerms, HysteresisGivesDifferentBiasWarmingAndCoolingAtTheSameTemperature) {
  GyroErrorParams p;
  p.x.thermal_hysteresis_dps = 0.05;
  p.thermal_hysteresis_width_degC = 2.0;
  GyroErrorGenerator gyro = make(p);
  // Warm 15 -> 35 degC, then cool 35 -> 15, 1e-3 degC per sample; read at 25 degC each way.
  double warming = 0.0, cooling = 0.0;
  const int steps = 20000;
  for (int k = 0; k <= steps; ++k) {
    const double temp = 15.0 + 20.0 * k / steps;
    const double raw = gyro.next_with(truth(0.0, 0.0, 0.0, temp, {})).raw_x_dps;
    if (k == steps / 2) warming = raw;
  }
  for (int k = 1; k <= steps; ++k) {
    const double temp = 35.0 - 20.0 * k / steps;
    const double raw = gyro.next_with(truth(0.0, 0.0, 0.0, temp, {})).raw_x_dps;
    if (k == steps / 2) cooling = raw;
  }
  // After 10 degC (5 W) in one direction the state has moved to within exp(-5) of the distance
  // it started from: from 0 to +1 warming, from about +1 to -1 cooling.
  EXPECT_NEAR(warming, 0.05, 0.05 * std::exp(-5.0) + 1e-12);
  EXPECT_NEAR(cooling, -0.05, 2.0 * 0.05 * std::exp(-5.0) + 1e-12);
  EXPECT_GT(warming - cooling, 0.098);
  // At constant temperature the state stays.
  const double held = gyro.next_with(truth(0.0, 0.0, 0.0, 15.0, {})).raw_x_dps;
  EXPECT_EQ(gyro.next_with(truth(0.0, 0.0, 0.0, 15.0, {})).raw_x_dps, held);
}

TEST(NonlinearTerms, BiasProportionalToTheRateOfTemperatureChange) {
  GyroErrorParams p;
  p.x.bias_temp_rate_dps_per_degC_per_min = 0.003;
  p.temperature_rate_time_constant_s = 0.0;  // no lag: the per-sample difference
  GyroErrorGenerator gyro = make(p);
  // 80 degC/min = 1/1500 degC per sample at 2 kHz.
  double raw = 0.0;
  for (int k = 0; k < 100; ++k) {
    raw = gyro.next_with(truth(0.0, 0.0, 0.0, 25.0 + k * (80.0 / 60.0 / kFs), {})).raw_x_dps;
  }
  EXPECT_NEAR(raw, 0.003 * 80.0, 1e-9);
  // With the lag, the step response of the filtered rate after one time constant.
  p.temperature_rate_time_constant_s = 2.0;
  GyroErrorGenerator lagged = make(p);
  const int n = static_cast<int>(2.0 * kFs);
  for (int k = 0; k <= n; ++k) {
    raw = lagged.next_with(truth(0.0, 0.0, 0.0, 25.0 + k * (80.0 / 60.0 / kFs), {})).raw_x_dps;
  }
  EXPECT_NEAR(raw, 0.003 * 80.0 * (1.0 - std::exp(-1.0)), 1e-4);
}

TEST(SimulatedAccelerometer, TiltedPlanSegmentsGiveTheDocumentedGravity) {
  GyroErrorParams p;
  p.has_z = true;
  p.accelerometer.present = true;  // noiseless
  p.x.g_sensitivity_dps_per_g = {0.0, 0.1, 0.0};
  const char* text = R"(
[[segment]]
duration_s = 0.01
[[segment]]
duration_s = 0.01
tilt = { axis = "x", angle_deg = 90.0 }
[[segment]]
duration_s = 0.01
tilt = { axis = [0.0, 1.0, 0.0], angle_deg = -90.0 }
[[segment]]
duration_s = 0.01
tilt = { axis = "x", angle_deg = 0.0 }
offset_m = [2.0, 0.0, 0.0]
z = 180.0
[[segment]]
duration_s = 0.01
vibration = { amplitude_g = 2.0, frequency_hz = 25.0, direction = "-y" }
)";
  Expected<SimulationPlan> plan = parse_simulation_plan(text, "plan.toml", 25.0);
  ASSERT_TRUE(plan.ok()) << plan.error().message();
  Expected<protocol::Recording> run = simulate_plan(plan.value(), p, kFs, 1);
  ASSERT_TRUE(run.ok()) << run.error().message();
  const protocol::Recording& r = run.value();
  ASSERT_TRUE(r.has_acc);
  ASSERT_EQ(r.size(), 100u);
  // Level: +1 g on z; tilted 90 deg about x: +1 g on y (and the g-sensitivity's 0.1 deg/s on x);
  // -90 deg about y: +1 g on x.
  EXPECT_EQ(r.acc_z_g[5], 1.0);
  EXPECT_EQ(r.acc_x_g[5], 0.0);
  EXPECT_EQ(r.raw_x_dps[5], 0.0);
  EXPECT_EQ(r.acc_y_g[25], 1.0);
  EXPECT_EQ(r.acc_z_g[25], 0.0);
  EXPECT_DOUBLE_EQ(r.raw_x_dps[25], 0.1);
  EXPECT_EQ(r.acc_x_g[45], 1.0);
  // The centrifuge: 180 deg/s at 2 m along x, level.
  EXPECT_NEAR(r.acc_x_g[65], -std::numbers::pi * std::numbers::pi * 2.0 / kStandardGravity, 1e-12);
  EXPECT_NEAR(r.acc_z_g[65], 1.0, 1e-12);
  // The shaker: 2 g along -y at 25 Hz, the peak a quarter period (10 ms = 20 samples) in; the
  // attitude turned by the centrifuge's 1.8 deg about z before.
  EXPECT_NEAR(r.acc_y_g[80 + 5], -2.0 * std::sin(2.0 * std::numbers::pi * 25.0 * 0.0025), 1e-9);
  EXPECT_NEAR(r.acc_z_g[85], 1.0, 1e-9);
}

TEST(SimulatedAccelerometer, PresetsWithAnAccelerometerWriteItsNoisyReading) {
  const GyroErrorParams mpu = gyro_preset("mpu6000").value();
  Expected<protocol::Recording> run =
      simulate(TurntableProfile::same(RateProfile::constant(0.0)), mpu, kFs, 20000, 3);
  ASSERT_TRUE(run.ok());
  const protocol::Recording& r = run.value();
  ASSERT_TRUE(r.has_acc);
  double sum = 0.0, squares = 0.0;
  for (const double a : r.acc_z_g) {
    sum += a;
    squares += (a - 1.0) * (a - 1.0);
  }
  const double n = static_cast<double>(r.size());
  EXPECT_NEAR(sum / n, 1.0, 5e-4);
  // 400 ug/sqrt(Hz) over 260 Hz.
  EXPECT_NEAR(std::sqrt(squares / n), 400e-6 * std::sqrt(260.0), 2e-4);
  // The accelerometer's noise has its own sub-stream: the gyro's raw values are those of the
  // same gyro without an accelerometer.
  GyroErrorParams no_acc = mpu;
  no_acc.accelerometer.present = false;
  Expected<protocol::Recording> without =
      simulate(TurntableProfile::same(RateProfile::constant(0.0)), no_acc, kFs, 20000, 3);
  ASSERT_TRUE(without.ok());
  EXPECT_FALSE(without.value().has_acc);
  EXPECT_EQ(without.value().raw_x_dps, r.raw_x_dps);
  EXPECT_EQ(without.value().raw_z_dps, r.raw_z_dps);
}

TEST(SimulationPlanKeys, ErrorsNameTheKey) {
  Expected<SimulationPlan> bad = parse_simulation_plan(
      "[[segment]]\nduration_s = 1.0\ntilt = { axis = \"w\", angle_deg = 5.0 }\n", "plan.toml",
      25.0);
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().where.find("segment[1].tilt.axis"), std::string::npos)
      << bad.error().message();
  bad = parse_simulation_plan(
      "[[segment]]\nduration_s = 1.0\nvibration = { amplitude_g = -1.0, frequency_hz = 5.0 }\n",
      "plan.toml", 25.0);
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().where.find("segment[1].vibration.amplitude_g"), std::string::npos)
      << bad.error().message();
  bad = parse_simulation_plan("[[segment]]\nduration_s = 1.0\noffset_m = [1.0, 2.0]\n", "plan.toml",
                              25.0);
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().where.find("segment[1].offset_m"), std::string::npos)
      << bad.error().message();
}

TEST(CalibrationScenarioAccelerations, TiltTableCentrifugeShakerAndBothThermalDirections) {
  const SimulationPlan plan = calibration_plan(160.0, 25.0);
  int tilts = 0, offsets = 0, shakes = 0, warming = 0, cooling = 0;
  double max_centripetal_g = 0.0;
  for (const SimulationSegment& s : plan.segments) {
    if (s.tilt) ++tilts;
    if (s.offset_m != Vector3{}) {
      ++offsets;
      const double w = s.rates.rate_z_dps(0.9) * std::numbers::pi / 180.0;
      const double r = std::hypot(s.offset_m[0], s.offset_m[1]);
      max_centripetal_g = std::max(max_centripetal_g, w * w * r / kStandardGravity);
    }
    if (s.vibration.amplitude_g > 0.0) ++shakes;
    const double dT = s.temperature.at(s.duration_s) - s.temperature.at(0.0);
    if (dT > 0.0) ++warming;
    if (dT < 0.0) ++cooling;
  }
  EXPECT_EQ(tilts, 6 + 2);  // the tilt table, and level for each centrifuge run
  EXPECT_EQ(offsets, 16);
  EXPECT_NEAR(max_centripetal_g, 3.0, 1e-9);
  EXPECT_EQ(shakes, 6);
  EXPECT_EQ(warming, 2);
  EXPECT_EQ(cooling, 1);
}

TEST(NonlinearTerms, ValidationNamesTheNewFields) {
  GyroErrorParams p;
  p.x.g_sensitivity_dps_per_g[1] = std::nan("");
  EXPECT_EQ(validate(p).error().where, "x.g_sensitivity_dps_per_g[1]");
  p = GyroErrorParams{};
  p.y.thermal_hysteresis_dps = INFINITY;
  EXPECT_EQ(validate(p).error().where, "y.thermal_hysteresis_dps");
  p = GyroErrorParams{};
  p.thermal_hysteresis_width_degC = 0.0;
  EXPECT_EQ(validate(p).error().where, "thermal_hysteresis_width_degC");
  p = GyroErrorParams{};
  p.temperature_rate_time_constant_s = -1.0;
  EXPECT_EQ(validate(p).error().where, "temperature_rate_time_constant_s");
  p = GyroErrorParams{};
  p.accelerometer.noise_density_g_per_sqrt_hz = -1.0;
  EXPECT_EQ(validate(p).error().where, "accelerometer.noise_density_g_per_sqrt_hz");
}

// --errors: one term alone is the difference from none; an unknown name is refused by name.
TEST(NonlinearTerms, SimulateErrorsOptionKeepsTheNamedTermsOnly) {
  SimulateRequest r;
  r.scenario = "static";
  r.preset = "mpu6000";
  r.samples = 2000;
  r.errors = "none";
  const protocol::Recording none = simulate_request(r).value().recordings[0].recording;
  r.errors = "g_sensitivity";
  const protocol::Recording g = simulate_request(r).value().recordings[0].recording;
  r.errors = "g_sensitivity,cubic";  // cubic adds nothing at rest
  const protocol::Recording g_cubic = simulate_request(r).value().recordings[0].recording;
  // At rest, level: x gains G_x . (0, 0, 1) = 0.06 deg/s (through the bandwidth, settled).
  const std::size_t k = 1000;
  EXPECT_NEAR((g.raw_x_dps[k] - g.floor_x_dps[k]) - (none.raw_x_dps[k] - none.floor_x_dps[k]), 0.06,
              1e-9);
  EXPECT_EQ(g.raw_x_dps, g_cubic.raw_x_dps);
  EXPECT_EQ(g.acc_z_g, none.acc_z_g);  // the accelerometer's draws do not depend on the terms
  r.errors = "g_sensitivity,cubicle";
  Expected<SimulationOutput> bad = simulate_request(r);
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.error().where, "--errors");
  EXPECT_NE(bad.error().what.find("cubicle"), std::string::npos);
}

}  // namespace
}  // namespace gyrogate::calib
