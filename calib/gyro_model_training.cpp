#include "calib/gyro_model_training.hpp"

#include "calib/parallel_evaluator.hpp"

namespace gyrogate::calib {

Expected<model::GyroTrainReport> train_gyro_model_file(
    const std::vector<ConditionInput>& conditions, const GyroModelTrainingOptions& options) {
  if (conditions.empty() || conditions.front().recording == nullptr) {
    return Error{"recordings", "none given"};
  }
  const std::size_t axes = conditions.front().recording->axis_count();
  std::vector<model::GyroSeries> series;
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
    model::GyroSeries s;
    for (std::size_t a = 0; a < axes; ++a) {
      s.raw_dps[a] = r.raw_dps(a);
      s.reference_dps[a] = r.ref_dps(a);
    }
    s.temp_degC = r.temp_degC;
    s.begin = c.train_begin;
    s.end = c.train_end;
    series.push_back(s);
  }
  if (series.empty()) return Error{"recordings", "none has training rows"};
  model::GyroTrainOptions o;
  o.axes = static_cast<int>(axes);
  o.rate_taps = options.rate_taps;
  o.lead_taps = options.lead_taps;
  o.lead_max_noise_gain = options.lead_max_noise_gain;
  o.scale_temperature = options.scale_temperature;
  for (model::ElmSearchOptions* s : {&o.search, &o.selection_search}) {
    s->pso.seed = options.seed;
    s->elm_seed = options.seed;
  }
  if (options.iterations) o.search.pso.iterations = *options.iterations;
  if (options.swarm) o.search.pso.swarm_size = *options.swarm;
  auto r = model::train_gyro_model(series, o, parallel_evaluator(options.threads));
  if (!r) return Error{"ours: " + r.error().where, r.error().what};
  return r;
}

}  // namespace gyrogate::calib
