// Named simulation plans beyond the paper's (calib/sim/simulator.hpp paper_scenario): the run a lab
// would make to calibrate a three-axis gyro, and the held-out recordings that test a model on
// dynamics, coupling, range and temperature. Each is a SimulationPlan scaled by the gyro's range
// of use R (deg/s, gyro_preset_range_of_use_dps) around its reference temperature T_ref; the
// caller runs it with simulate_plan() at the gyro's sample rate (the model's delay taps are in
// samples of that rate). Pure.
//
// Every change of a constant rate (the calibration's levels, the held-out steps) is a ramp at
// the rate table's acceleration, kTableAccelerationDps2, within the level's dwell; the reference
// follows it. (An instant step would be a reference no table makes, and through the sensor's
// bandwidth an error no causal model can remove.)
//
// "calibration" (151.3 s; 302 600 samples at 2 kHz):
//   at each of T_ref - 20, T_ref, T_ref + 20 degC (constant, 21.1 s each):
//     0.5 s at rest;
//     about each axis alone (x, then y, then z), the rates +{0.05, 0.2, 0.4, 0.6, 0.8, 1.0} R
//       and back to rest, then the same negative, 0.3 s each;
//     about each axis alone, a chirp of amplitude 0.25 R from 0.5 to 39.5 Hz, 2 s;
//     all three axes at once, sines of 0.3 R at 1.5 / 3 / 4.5 Hz, 2 s;
//     (the chirps and sines end at 0 deg/s: whole periods, so the next segment follows on);
//     at T_ref only, the acceleration segments (28 s; the sensor's specific force,
//       calib/sim/specific_force.hpp):
//       the tilt table: gravity along +z, -z, +y, -y, +x, -x, 1 s each at rest (6 s);
//       the centrifuge: level, turning about z through 0.5, 1, 0.5, 0, -0.5, -1, -0.5, 0 R, 1 s
//         each, changed at 200 deg/s^2, at the radius giving 3 g at R (0.75 g at 0.5 R), offset
//         along +x, then along +y (16 s);
//       the shaker: 1 g at 30 Hz and 3 g at 80 Hz, 1 s each, along x, then y, then z (6 s);
//     then (not after T_ref + 20) the warm-up to the next temperature at rest, a chamber ramp of
//       20 degC at 80 degC/min (15 s);
//   then at rest the cool-down, a chamber ramp from T_ref + 20 to T_ref - 20 degC at 80 degC/min
//   (30 s): the same temperatures warming and cooling, so the hysteresis and the rate of change
//   of temperature show (calib/sim/gyro_error_model.hpp).
//   The attitude: level with z up at the start, turned by the rates (gravity moves in the sensor
//   frame while the table turns about x or y), set by the tilt table and level again for the
//   centrifuge.
//   The temperature changes are compressed in time (a chamber needs tens of minutes per step,
//   and ramps at 1..5 degC/min): the simulated gyro's bias and scale depend on the temperature,
//   its direction of change (the hysteresis, through the temperature moved, not the time) and
//   its rate of change (which the compression makes 16 to 80 times larger than in a real
//   chamber); only the slow noise terms (bias instability, rate random walk) have less time to
//   wander than in a real run. 151.3 s at 2 kHz keeps training within seconds (issue 15: 10 s,
//   three axes; issue 27: 20 s).
// The held-out recordings, 10 s each unless said (the ambient temperature profile given by the
// caller, the gyro's own warm-up for the presets, unless said):
//   heldout-sine-1hz       sines of 0.5 R at 1 Hz, phases 0, 2 pi / 3, 4 pi / 3 on x, y, z
//   heldout-sine-10hz      sines of 0.1 R at 10 Hz, the same phases
//   heldout-steps          steps of 1 s through +-{0.9, 0.45, 0.15, 0.7, 0.2, ...} R, orders
//                          rotated per axis (from the first level at t = 0)
//   heldout-chirp          chirps from 0.5 to 30 Hz over 10 s, amplitudes 0.1 / 0.07 / 0.05 R
//   heldout-ramp           rate ramps -R -> +R (x), +R -> -R (y), -0.5 R -> +0.5 R (z)
//   heldout-one-axis       x only: steps of 2.5 s (0.3, -0.5, 0.7, -0.2 R) + 0.2 R sine at
//                          3 Hz; y and z at rest
//   heldout-two-axes       x: 0.6 R sine at 1.5 Hz; y: steps of 2.5 s (-0.6, 0.4, -0.1, 0.8 R)
//                          + 0.1 R sine at 7 Hz; z at rest
//   heldout-outside-range  constant +1.5 R (x), -1.5 R (y), +1.5 R (z): outside the range
//                          calibrated
//   heldout-thermal-ramp   at rest, a chamber ramp from T_ref - 20 to T_ref + 20 degC at
//                          40 degC/min (60 s)
// and, not scaled by R (every preset's range holds them), the dynamics outside the calibration's
// band that a servo loop meets:
//   heldout-shocks         instant rate steps (shocks, the one exception to the table's
//                          acceleration): levels of 0.4 s through 0, 24, 8, 17, -24, -8, -17, 0,
//                          12, -12, 20, 2, -20, 5, 24, 0, -17, 8, -5, 17, -2, -24, 12, 0, -8
//                          deg/s (jumps of 2 to 48 deg/s); y the order rotated by 8 and its jumps
//                          0.4 / 3 s after x's, z rotated by 16 and 0.8 / 3 s after x's
//   heldout-vibration-60hz, -120hz, -200hz
//                          sines of 3 deg/s at 60, 120, 200 Hz on every axis, phases 0, 2 pi / 3,
//                          4 pi / 3 on x, y, z
//   heldout-broadband      band-limited random motion to 250 Hz: per axis the sum of sines at
//                          1, 2, ..., 250 Hz, all of one amplitude (3 deg/s RMS in all), phases
//                          uniform in [0, 2 pi) from splitmix64 seeded by kBroadbandSeeds (fixed:
//                          the motion is the same for every --seed, its noise is not); periodic
//                          with period 1 s, nothing above 250 Hz
// and, each error term of the accelerations and the temperature excited otherwise than in the
// calibration (issue 27; the ambient temperature unless said):
//   heldout-tilt           at rest, 2 s each at the attitudes 45 deg about x, 30 deg about y,
//                          -120 deg about x, 60 deg about (1, 1, 0), 150 deg about y (10 s)
//   heldout-centrifuge     level, about z through 0.3, 0.85, -0.65, -0.9 R (2.5 s each, changed
//                          at 200 deg/s^2) at 0.8 of the calibration's radius, offset along
//                          (1, -1, 0) (10 s)
//   heldout-shaker         at rest, 2.5 s each: 2 g at 50 Hz along (1, 1, 1), 2.5 g at 120 Hz
//                          along z, 0.5 g at 15 Hz along y, 1.5 g at 200 Hz along x (10 s)
//   heldout-thermal-cycle  at rest, T_ref -> T_ref + 10 -> T_ref - 10 -> T_ref degC at
//                          40 degC/min (60 s)
//   heldout-combined       tilted 30 deg about x, offset 0.5 of the calibration's radius along x,
//                          rates 0.05 R sine at 2 Hz (x) and 0.6 R sine at 0.5 Hz (z), 1 g at
//                          60 Hz along z, warming from T_ref at 30 degC/min (10 s)
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "base/expected.hpp"
#include "calib/sim/simulator.hpp"
#include "calib/sim/specific_force.hpp"

namespace gyrogate::calib {

inline constexpr std::string_view kCalibrationScenario = "calibration";
// The rate table's angular acceleration between constant rates, deg/s^2 (a servo rate table's
// order; 200 deg/s is reached in 0.1 s).
inline constexpr double kTableAccelerationDps2 = 2000.0;

// The calibration's acceleration segments (issue 27; see the top of this file).
// The tilt table: six static attitudes (TableTilt's axis and angle) putting gravity along +z,
// -z, +y, -y, +x, -x in that order, kTiltDwellS each at rest.
struct CalibrationTilt {
  Vector3 axis;
  double angle_deg = 0.0;
};
[[nodiscard]] std::array<CalibrationTilt, 6> calibration_tilts();
inline constexpr double kTiltDwellS = 1.0;
// The centrifuge: about z (vertical, the sensor level), the sensor at the radius that gives
// kCentrifugeAtRangeG of centripetal acceleration at the range of use R
// (centrifuge_radius_m(R) = 3 g / (R in rad/s)^2: 3.77 m for R = 160 deg/s, 2.41 m for 200),
// offset along +x, then along +y; the levels kCentrifugeLevels times R, kCentrifugeDwellS each,
// changed at kCentrifugeAccelerationDps2 (a centrifuge's gentler start: the tangential
// acceleration stays near 1 g).
inline constexpr double kCentrifugeAtRangeG = 3.0;
inline constexpr double kCentrifugeDwellS = 1.0;
inline constexpr double kCentrifugeAccelerationDps2 = 200.0;
inline constexpr std::array<double, 8> kCentrifugeLevels = {0.5,  1.0,  0.5,  0.0,
                                                            -0.5, -1.0, -0.5, 0.0};
[[nodiscard]] double centrifuge_radius_m(double range_dps);
// The shaker: along x, then y, then z, each of these sines for kShakerDwellS, at rest and level.
struct CalibrationVibration {
  double amplitude_g = 0.0;
  double frequency_hz = 0.0;
};
inline constexpr std::array<CalibrationVibration, 2> kCalibrationVibrations = {
    {{1.0, 30.0}, {3.0, 80.0}}};
inline constexpr double kShakerDwellS = 1.0;
// The chamber's ramps of the calibration (warm-ups between its temperatures, the cool-down).
inline constexpr double kCalibrationRampDegCPerMin = 80.0;

// The vibration sines' amplitude and the broadband motion's RMS (deg/s), its highest
// frequency (Hz) and the seeds of its x, y and z phases.
inline constexpr double kVibrationAmplitudeDps = 3.0;
inline constexpr double kBroadbandRmsDps = 3.0;
inline constexpr double kBroadbandMaxHz = 250.0;
inline constexpr std::array<std::uint64_t, 3> kBroadbandSeeds = {0x62726F6164ULL, 0x62616E64ULL,
                                                                 0x323530ULL};

// One sine of the broadband motion: amplitude_dps sin(2 pi frequency_hz t + phase_rad).
struct BroadbandComponent {
  double frequency_hz = 0.0;
  double amplitude_dps = 0.0;
  double phase_rad = 0.0;
};

// The broadband motion's sines for one phase seed: 1, 2, ..., kBroadbandMaxHz Hz, of amplitude
// kBroadbandRmsDps sqrt(2 / 250), phases from splitmix64(seed). broadband_profile is their sum.
[[nodiscard]] std::vector<BroadbandComponent> broadband_components(std::uint64_t seed);
[[nodiscard]] RateProfile broadband_profile(std::uint64_t seed);

[[nodiscard]] SimulationPlan calibration_plan(double range_dps, double reference_temp_degC);

// The held-out names above, in that order.
[[nodiscard]] std::span<const std::string_view> held_out_scenario_names();

// The held-out plan `name`; an Error naming "--scenario" and the known names otherwise.
[[nodiscard]] Expected<SimulationPlan> held_out_plan(std::string_view name, double range_dps,
                                                     double reference_temp_degC,
                                                     const TemperatureProfile& ambient);

// The index of a held-out name in held_out_scenario_names(), -1 when it is none: the sub-seed of
// its recording is derive_seed(seed, index), so a recording written alone (--scenario NAME) and
// in the set (--heldout DIR) is the same.
[[nodiscard]] int held_out_index(std::string_view name);

}  // namespace gyrogate::calib
