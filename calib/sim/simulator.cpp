#include "calib/sim/simulator.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <optional>
#include <utility>

#include "base/number_text.hpp"
#include "calib/sim/gyro_presets.hpp"

namespace gyrogate::calib {

namespace {

// The recording of n samples whose truth at sample k (rates, temperature, specific force) is
// filled by `truth(k, t_k, &sensor_truth)`.
template <typename Truth>
protocol::Recording run_generator(GyroErrorGenerator& gyro, std::size_t n_samples,
                                  double sample_rate_hz, Truth truth) {
  const bool has_z = gyro.params().has_z;
  const bool has_acc = gyro.params().accelerometer.present;
  protocol::Recording recording;
  recording.has_reference = true;
  recording.has_floor = true;
  recording.has_z = has_z;
  recording.has_acc = has_acc;
  for (std::vector<double>* column :
       {&recording.time_s, &recording.raw_x_dps, &recording.raw_y_dps, &recording.temp_degC,
        &recording.ref_x_dps, &recording.ref_y_dps, &recording.floor_x_dps,
        &recording.floor_y_dps}) {
    column->reserve(n_samples);
  }
  if (has_z) {
    for (std::vector<double>* column :
         {&recording.raw_z_dps, &recording.ref_z_dps, &recording.floor_z_dps}) {
      column->reserve(n_samples);
    }
  }
  if (has_acc) {
    for (std::size_t a = 0; a < 3; ++a) recording.acc_g(a).reserve(n_samples);
  }
  for (std::size_t k = 0; k < n_samples; ++k) {
    const double t_s = static_cast<double>(k) / sample_rate_hz;
    SensorTruth sensor;
    truth(k, t_s, &sensor);
    if (!has_z) sensor.rate_dps[2] = 0.0;
    const GyroSample sample = gyro.next_with(sensor);
    recording.time_s.push_back(t_s);
    recording.raw_x_dps.push_back(sample.raw_x_dps);
    recording.raw_y_dps.push_back(sample.raw_y_dps);
    recording.temp_degC.push_back(sample.temp_degC);
    recording.ref_x_dps.push_back(sensor.rate_dps[0]);
    recording.ref_y_dps.push_back(sensor.rate_dps[1]);
    recording.floor_x_dps.push_back(sample.floor_x_dps);
    recording.floor_y_dps.push_back(sample.floor_y_dps);
    if (has_z) {
      recording.raw_z_dps.push_back(sample.raw_z_dps);
      recording.ref_z_dps.push_back(sensor.rate_dps[2]);
      recording.floor_z_dps.push_back(sample.floor_z_dps);
    }
    if (has_acc) {
      for (std::size_t a = 0; a < 3; ++a) recording.acc_g(a).push_back(sample.acc_g[a]);
    }
  }
  return recording;
}

// The rates' derivative [deg/s^2] at t_s, a central difference over one sample period.
Vector3 rate_derivative_dps2(const TurntableProfile& rates, double t_s, double dt_s) {
  const double h = 0.5 * dt_s;
  return {(rates.rate_x_dps(t_s + h) - rates.rate_x_dps(t_s - h)) / dt_s,
          (rates.rate_y_dps(t_s + h) - rates.rate_y_dps(t_s - h)) / dt_s,
          (rates.rate_z_dps(t_s + h) - rates.rate_z_dps(t_s - h)) / dt_s};
}

}  // namespace

Expected<protocol::Recording> simulate(const TurntableProfile& profile,
                                       const GyroErrorParams& params, double sample_rate_hz,
                                       std::size_t n_samples, std::uint64_t seed) {
  if (Status status = profile.validate(); !status.ok()) {
    return Error{"profile." + status.error().where, status.error().what};
  }
  Expected<GyroErrorGenerator> created = GyroErrorGenerator::create(params, sample_rate_hz, seed);
  if (!created.ok()) return created.error();
  // Level with z up, turned by the rates; no offset, no vibration.
  GravityDirection gravity;
  const double dt_s = 1.0 / sample_rate_hz;
  return run_generator(created.value(), n_samples, sample_rate_hz,
                       [&](std::size_t, double t_s, SensorTruth* truth) {
                         truth->rate_dps = {profile.rate_x_dps(t_s), profile.rate_y_dps(t_s),
                                            profile.rate_z_dps(t_s)};
                         truth->temp_degC = params.temperature.at(t_s);
                         truth->specific_force_g = gravity.up();
                         gravity.advance(truth->rate_dps, dt_s);
                       });
}

double SimulationPlan::duration_s() const {
  double total = 0.0;
  for (const SimulationSegment& segment : segments) total += segment.duration_s;
  return total;
}

Status SimulationPlan::validate() const {
  if (segments.empty()) return Error{"segment", "a plan needs at least one segment"};
  for (std::size_t i = 0; i < segments.size(); ++i) {
    const std::string where = "segment[" + std::to_string(i) + "]";
    const SimulationSegment& segment = segments[i];
    if (!std::isfinite(segment.duration_s) || segment.duration_s <= 0.0) {
      return Error{where + ".duration_s",
                   "must be finite and > 0, got " + shortest_number_text(segment.duration_s)};
    }
    if (Status s = segment.rates.validate(); !s.ok()) {
      return Error{where + ".rates." + s.error().where, s.error().what};
    }
    if (Status s = segment.temperature.validate(); !s.ok()) {
      return Error{where + ".temperature." + s.error().where, s.error().what};
    }
    if (segment.tilt) {
      if (Status s = segment.tilt->validate(); !s.ok()) {
        return Error{where + ".tilt." + s.error().where, s.error().what};
      }
    }
    for (std::size_t a = 0; a < 3; ++a) {
      if (!std::isfinite(segment.offset_m[a])) {
        return Error{where + ".offset_m[" + std::to_string(a) + "]", "must be finite"};
      }
    }
    if (Status s = segment.vibration.validate(); !s.ok()) {
      return Error{where + ".vibration." + s.error().where, s.error().what};
    }
  }
  return Done{};
}

Expected<protocol::Recording> simulate_plan(const SimulationPlan& plan,
                                            const GyroErrorParams& params, double sample_rate_hz,
                                            std::uint64_t seed) {
  if (Status status = plan.validate(); !status.ok()) return status.error();
  Expected<GyroErrorGenerator> created = GyroErrorGenerator::create(params, sample_rate_hz, seed);
  if (!created.ok()) return created.error();
  const double total_s = plan.duration_s();
  const std::size_t n_samples =
      std::max<std::size_t>(1, static_cast<std::size_t>(std::llround(total_s * sample_rate_hz)));
  std::size_t segment = 0;
  double start_s = 0.0;
  const double dt_s = 1.0 / sample_rate_hz;
  GravityDirection gravity(plan.segments.front().tilt ? plan.segments.front().tilt->up()
                                                      : Vector3{0.0, 0.0, 1.0});
  return run_generator(
      created.value(), n_samples, sample_rate_hz, [&](std::size_t, double t_s, SensorTruth* truth) {
        while (segment + 1 < plan.segments.size() &&
               t_s >= start_s + plan.segments[segment].duration_s) {
          start_s += plan.segments[segment].duration_s;
          ++segment;
          if (plan.segments[segment].tilt) gravity.reset(plan.segments[segment].tilt->up());
        }
        const SimulationSegment& s = plan.segments[segment];
        const double local_s = t_s - start_s;
        truth->rate_dps = {s.rates.rate_x_dps(local_s), s.rates.rate_y_dps(local_s),
                           s.rates.rate_z_dps(local_s)};
        truth->temp_degC = s.temperature.at(local_s);
        Vector3 force = gravity.up();
        const bool has_offset =
            s.offset_m[0] != 0.0 || s.offset_m[1] != 0.0 || s.offset_m[2] != 0.0;
        if (has_offset) {
          const Vector3 rotation = rotation_specific_force_g(
              truth->rate_dps, rate_derivative_dps2(s.rates, local_s, dt_s), s.offset_m);
          for (std::size_t a = 0; a < 3; ++a) force[a] += rotation[a];
        }
        if (s.vibration.amplitude_g > 0.0) {
          const Vector3 vibration = s.vibration.at(local_s);
          for (std::size_t a = 0; a < 3; ++a) force[a] += vibration[a];
        }
        truth->specific_force_g = force;
        gravity.advance(truth->rate_dps, dt_s);
      });
}

TurntableProfile paper_moving_profile() {
  const double quarter_turn_rad = 0.5 * std::numbers::pi;
  const auto axis = [](std::vector<RateStep> steps, double phase_rad) {
    return RateProfile::sum({RateProfile::steps(std::move(steps)),
                             RateProfile::sine(2.5, 1.0, 0.0, phase_rad),
                             RateProfile::sine(0.5, 10.0, 0.0, phase_rad)});
  };
  return TurntableProfile{
      axis({{2.5, -2.0}, {2.5, -10.0}, {2.5, -17.0}, {2.5, -6.0}}, 0.0),
      axis({{2.5, -10.0}, {2.5, -2.0}, {2.5, -6.0}, {2.5, -17.0}}, quarter_turn_rad),
      axis({{2.5, -6.0}, {2.5, -17.0}, {2.5, -2.0}, {2.5, -10.0}}, 2.0 * quarter_turn_rad)};
}

TurntableProfile calibration_sweep_profile() {
  std::vector<RateStep> steps;
  for (double rate = -25.0; rate <= 5.0 + 1e-9; rate += 2.5) steps.push_back({0.4, rate});
  const double duration_s = 0.4 * static_cast<double>(steps.size());
  const auto axis = [&](double phase_rad) {
    return RateProfile::sum({RateProfile::steps(steps),
                             RateProfile::chirp(3.0, 0.2, 20.0, duration_s, 0.0),
                             RateProfile::sine(1.0, 3.0, 0.0, phase_rad)});
  };
  return TurntableProfile{axis(0.0), axis(0.5 * std::numbers::pi), axis(std::numbers::pi)};
}

Expected<std::vector<ScenarioRecording>> paper_scenario(std::uint64_t seed,
                                                        const GyroErrorParams& params) {
  struct Plan {
    const char* name;
    TurntableProfile profile;
    std::size_t samples;
    std::size_t training;
  };
  const std::vector<Plan> plans = {
      {"rate_0", TurntableProfile::same(RateProfile::constant(0.0)), kPaperTrainingSamples + 20000,
       kPaperTrainingSamples},
      {"rate_m1", TurntableProfile::same(RateProfile::constant(-1.0)),
       kPaperTrainingSamples + 19900, kPaperTrainingSamples},
      {"rate_m20", TurntableProfile::same(RateProfile::constant(-20.0)),
       kPaperTrainingSamples + 2201, kPaperTrainingSamples},
      {"moving", paper_moving_profile(), 20000, 0},
      {"sweep", calibration_sweep_profile(), kCalibrationSweepSamples, kCalibrationSweepSamples},
  };
  std::vector<ScenarioRecording> recordings;
  for (std::size_t i = 0; i < plans.size(); ++i) {
    Expected<protocol::Recording> recording = simulate(
        plans[i].profile, params, kDefaultSampleRateHz, plans[i].samples, derive_seed(seed, i));
    if (!recording.ok()) return recording.error();
    recordings.push_back(
        ScenarioRecording{plans[i].name, std::move(recording).value(), plans[i].training});
  }
  return recordings;
}

std::vector<ScenarioRecording> paper_scenario(std::uint64_t seed) {
  // The paper preset is fixed and valid, so neither call can fail.
  return paper_scenario(seed, gyro_preset("paper").value()).value();
}

}  // namespace gyrogate::calib
