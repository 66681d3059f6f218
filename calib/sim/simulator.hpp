// Simulated turntable recordings: a gyro error model (calib/sim/gyro_error_model.hpp) driven by a
// turntable profile (calib/sim/turntable_profile.hpp), in the project's recording format
// (protocol/recording_csv.hpp), and the paper's experiment as a ready scenario.
//
// Everything is deterministic from the seed: the same arguments give bit-identical recordings
// (on the same standard library; see calib/sim/normal_source.hpp). Functions are pure (no global
// state) and may run concurrently.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "base/expected.hpp"
#include "calib/sim/gyro_error_model.hpp"
#include "calib/sim/specific_force.hpp"
#include "calib/sim/turntable_profile.hpp"
#include "protocol/recording_csv.hpp"

namespace gyrogate::calib {

// n_samples samples at t_k = k / sample_rate_hz, k = 0 .. n_samples - 1: raw rates and
// temperature from GyroErrorGenerator(params, sample_rate_hz, seed) fed the true rates
// profile.rate_x_dps(t_k), rate_y_dps(t_k), rate_z_dps(t_k); the reference columns are those
// true rates (has_reference = true), the floor columns the generator's floor of each sample
// (has_floor = true; calib/sim/gyro_error_model.hpp). A three-axis gyro (params.has_z) gives a
// three-axis recording (has_z, raw_z_dps, ref_z_dps and floor_z_dps filled), a two-axis one a
// two-axis recording. The sensor starts level with z up and turns with the rates (its specific
// force is gravity alone: calib/sim/specific_force.hpp); a gyro with an accelerometer
// (params.accelerometer.present) gives the acc columns (has_acc), the accelerometer's reading.
// Error when the profile or the parameters are invalid or the sample rate is not finite and > 0.
[[nodiscard]] Expected<protocol::Recording> simulate(const TurntableProfile& profile,
                                                     const GyroErrorParams& params,
                                                     double sample_rate_hz, std::size_t n_samples,
                                                     std::uint64_t seed);

// --- Plans: segments of rates and temperatures (a rate table in a thermal chamber). ----------
// One segment: its duration, each axis' rate profile and the sensor temperature, both in the
// segment's own time (from 0 at the segment's start), and what moves the sensor besides
// (calib/sim/specific_force.hpp): the table's tilt at the segment's start (none: the attitude goes
// on from the previous segment's end, level with z up before the first), the sensor's offset from
// the centre of rotation, and a shaker's vibration.
struct SimulationSegment {
  SimulationSegment() = default;
  SimulationSegment(double duration, TurntableProfile segment_rates,
                    const TemperatureProfile& segment_temperature)
      : duration_s(duration), rates(std::move(segment_rates)), temperature(segment_temperature) {}

  double duration_s = 0.0;  // > 0
  TurntableProfile rates;
  TemperatureProfile temperature;
  std::optional<TableTilt> tilt;
  Vector3 offset_m{};  // [m], sensor frame; 0 = on the axis
  LinearVibration vibration;
};
struct SimulationPlan {
  std::vector<SimulationSegment> segments;  // at least one

  // The sum of the durations.
  [[nodiscard]] double duration_s() const;
  // Errors name the element: "segment[2].duration_s", "segment[0].rates.x.sine.frequency_hz",
  // "segment[1].temperature.time_constant_s" (indices from 0).
  [[nodiscard]] Status validate() const;
};

// The samples k = 0 .. n - 1 at t_k = k / sample_rate_hz, n = round(duration_s * fs) (at least
// 1): sample k lies in the segment whose [start, start + duration) holds t_k and takes its rates
// and temperature at t_k - start. One generator runs through all segments (its noise processes,
// filter and quantiser go on across a boundary: the gyro stays powered while the table and the
// chamber change), fed the segment's temperature (params.temperature is not used) and its
// specific force: gravity for the attitude (the segment's tilt, turned by the rates), plus the
// rotation's at the segment's offset (dw/dt from the rates over one sample period) and the
// vibration. The recording is that of simulate() otherwise (reference, floor and acc columns).
[[nodiscard]] Expected<protocol::Recording> simulate_plan(const SimulationPlan& plan,
                                                          const GyroErrorParams& params,
                                                          double sample_rate_hz,
                                                          std::uint64_t seed);

// --- The paper's experiment (SUMMARY.md). ----------------------------------------------------
inline constexpr std::size_t kPaperTrainingSamples = 100;

struct ScenarioRecording {
  std::string name;
  protocol::Recording recording;
  // The first training_samples rows form the training set, the rest the test set;
  // 0 = the whole recording is held out for testing.
  std::size_t training_samples = 0;
};

// The moving reference of the "moving" recording, 10 s long, within about [-20, +1] deg/s (the
// range the constant-rate recordings train on):
//   x: steps -2, -10, -17, -6 deg/s of 2.5 s each + 2.5 sin(2 pi 1 Hz t) + 0.5 sin(2 pi 10 Hz t)
//   y: steps -10, -2, -6, -17 deg/s of 2.5 s each + the same sines shifted by pi/2
//   z: steps -6, -17, -2, -10 deg/s of 2.5 s each + the same sines shifted by pi
[[nodiscard]] TurntableProfile paper_moving_profile();

// A calibration run that goes beyond the paper: rate steps of 2.5 deg/s from -25 to +5 deg/s,
// 0.4 s each, plus a 3 deg/s chirp from 0.2 to 20 Hz and a 1 deg/s sine at 3 Hz (phase 0 on x,
// pi/2 on y, pi on z), 5.2 s in all.
// It trains our variant only (the paper's methods keep the paper's training set): a model that
// has seen only three constant rates has no information about rates in between or about motion.
inline constexpr std::size_t kCalibrationSweepSamples = 10400;
[[nodiscard]] TurntableProfile calibration_sweep_profile();

// The recordings, in this order, all at 2 kHz:
//   "rate_0"    0 deg/s on every axis,   100 + 20 000 samples (training_samples = 100)
//   "rate_m1"  -1 deg/s on every axis,   100 + 19 900 samples (training_samples = 100)
//   "rate_m20" -20 deg/s on every axis,  100 +  2 201 samples (training_samples = 100)
//   "moving"   paper_moving_profile(),  20 000 samples       (training_samples = 0)
//   "sweep"    calibration_sweep_profile(), 10 400 samples (all training; for our variant only)
// Each recording is an independent run of the same gyro (same parameters): its own time from
// t = 0 and its own sub-seed derive_seed(seed, index), index 0..4 in the order above. So the
// length or presence of one recording never changes another; the stochastic states (bias
// instability, rate random walk) start afresh in each, like separate power-ups.
// The first form uses gyro_preset("paper") (two axes); the second any valid parameters (three
// axes for a three-axis gyro).
[[nodiscard]] std::vector<ScenarioRecording> paper_scenario(std::uint64_t seed);
[[nodiscard]] Expected<std::vector<ScenarioRecording>> paper_scenario(
    std::uint64_t seed, const GyroErrorParams& params);

}  // namespace gyrogate::calib
