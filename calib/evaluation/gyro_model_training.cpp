#include "calib/evaluation/gyro_model_training.hpp"

#include <cmath>
#include <string>

#include "calib/evaluation/parallel_evaluator.hpp"
#include "calib/recording/recording_file.hpp"

namespace gyrogate::calib {

Expected<model::training::GyroTrainReport> train_gyro_model_file(
    const std::vector<ConditionInput>& conditions, const GyroModelTrainingOptions& options) {
  if (conditions.empty() || conditions.front().recording == nullptr) {
    return Error{"recordings", "none given"};
  }
  const std::size_t axes = conditions.front().recording->axis_count();
  std::vector<model::training::GyroSeries> series;
  for (const ConditionInput& c : conditions) {
    if (c.recording == nullptr) return Error{c.name, "has no recording"};
    if (c.recording->axis_count() != axes) {
      return Error{c.name, "has " + std::to_string(c.recording->axis_count()) +
                               " axes, the first recording " + std::to_string(axes) +
                               ": all recordings need the same axes"};
    }
    if (c.train_end == c.train_begin) continue;
    const protocol::Recording& r = *c.recording;
    if (!r.has_reference) return Error{c.name, "needs a turntable reference"};
    model::training::GyroSeries s;
    for (std::size_t a = 0; a < axes; ++a) {
      s.raw_dps[a] = r.raw_dps(a);
      s.reference_dps[a] = r.ref_dps(a);
    }
    s.temp_degC = r.temp_degC;
    if (r.has_acc) s.acc_g = {r.acc_x_g, r.acc_y_g, r.acc_z_g};
    s.begin = c.train_begin;
    s.end = c.train_end;
    series.push_back(s);
  }
  if (series.empty()) return Error{"recordings", "none has training rows"};
  model::training::GyroTrainOptions o;
  o.axes = static_cast<int>(axes);
  // The lead filter is designed in Hz (its contracts name frequencies and milliseconds): the
  // first training recording's rate; every other one must agree.
  double rate_hz = 0.0;
  for (const ConditionInput& c : conditions) {
    if (c.train_end == c.train_begin) continue;
    auto rate = sample_rate_hz(*c.recording);
    if (!rate) return Error{c.name, rate.error().message()};
    if (rate_hz == 0.0) {
      rate_hz = rate.value();
    } else if (std::abs(rate.value() - rate_hz) > 1e-3 * rate_hz) {
      return Error{c.name, "is sampled at " + std::to_string(rate.value()) +
                               " Hz, the first training recording at " + std::to_string(rate_hz) +
                               " Hz: all must agree"};
    }
  }
  o.sample_rate_hz = rate_hz;
  o.rate_taps = options.rate_taps;
  o.lead_taps = options.lead_taps;
  o.lead_max_noise_gain = options.lead_max_noise_gain;
  o.lead_contracts.max_error_over_raw = options.lead_max_error_over_raw;
  o.scale_temperature = options.scale_temperature;
  for (model::training::ElmSearchOptions* s : {&o.search, &o.selection_search}) {
    s->pso.seed = options.seed;
    s->elm_seed = options.seed;
  }
  if (options.iterations) o.search.pso.iterations = *options.iterations;
  if (options.swarm) o.search.pso.swarm_size = *options.swarm;
  auto r = model::training::train_gyro_model(series, o, parallel_evaluator(options.threads));
  if (!r) return Error{"ours: " + r.error().where, r.error().what};
  return r;
}

}  // namespace gyrogate::calib
