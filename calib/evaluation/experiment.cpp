#include "calib/evaluation/experiment.hpp"

#include <memory>
#include <optional>
#include <string>

#include "calib/evaluation/floor_metrics.hpp"
#include "calib/evaluation/parallel_evaluator.hpp"
#include "model/axis_compensator.hpp"
#include "model/training/dataset.hpp"

namespace gyrogate::calib {

std::string_view to_string(Method method) {
  switch (method) {
    case Method::kRaw:
      return "raw";
    case Method::kImprovedElm:
      return "improved ELM (paper)";
    case Method::kStandardElm:
      return "ELM (sigmoid)";
    case Method::kKalman:
      return "Kalman";
    case Method::kWavelet:
      return "wavelet";
    case Method::kOurs:
      return "ours (delay line + Huber)";
  }
  return "unknown";
}

std::string_view method_key(Method method) {
  switch (method) {
    case Method::kRaw:
      return "raw";
    case Method::kImprovedElm:
      return "improved_elm";
    case Method::kStandardElm:
      return "elm";
    case Method::kKalman:
      return "kalman";
    case Method::kWavelet:
      return "wavelet";
    case Method::kOurs:
      return "ours";
  }
  return "unknown";
}

std::vector<double> compensate_series(const model::AxisModel& axis_model,
                                      std::span<const double> raw_dps,
                                      std::span<const double> temp_degC) {
  model::AxisCompensator c(axis_model.elm ? std::make_shared<const model::ElmModel>(*axis_model.elm)
                                          : nullptr);
  std::vector<double> out(raw_dps.size());
  for (std::size_t i = 0; i < raw_dps.size(); ++i) {
    out[i] = c.correct(raw_dps[i], temp_degC.empty() ? 0.0 : temp_degC[i]);
  }
  return out;
}

namespace {

struct AxisView {
  std::span<const double> raw;
  std::span<const double> ref;
  std::span<const double> temp;
};

// An error when c's recording has other axes than `axes` (the first recording's).
std::optional<Error> different_axes(const ConditionInput& c, std::size_t axes) {
  if (c.recording->axis_count() == axes) return std::nullopt;
  return Error{c.name, "has " + std::to_string(c.recording->axis_count()) +
                           " axes, the first recording " + std::to_string(axes) +
                           ": all recordings need the same axes"};
}

AxisView axis_of(const protocol::Recording& r, int axis) {
  const auto a = static_cast<std::size_t>(axis);
  return AxisView{r.raw_dps(a), r.ref_dps(a), r.temp_degC};
}

Status run_axis(const std::vector<ConditionInput>& conditions, const ExperimentOptions& o, int axis,
                int axes, AxisResult& out) {
  out.axis = axis_name(static_cast<std::size_t>(axis));
  // Training sets: the training rows of every condition that has them.
  std::vector<model::training::AxisSeries> train_series, ours_series;
  std::vector<double> kalman_raw, kalman_ref;
  KalmanTuningOptions kalman_options;
  for (const ConditionInput& c : conditions) {
    if (c.train_end == c.train_begin) continue;
    const AxisView v = axis_of(*c.recording, axis);
    ours_series.push_back({v.raw, v.temp, v.ref, c.train_begin, c.train_end});
    if (c.calibration_only) continue;
    train_series.push_back({v.raw, v.temp, v.ref, c.train_begin, c.train_end});
    if (!kalman_raw.empty()) kalman_options.segment_starts.push_back(kalman_raw.size());
    kalman_raw.insert(kalman_raw.end(), v.raw.begin() + c.train_begin, v.raw.begin() + c.train_end);
    kalman_ref.insert(kalman_ref.end(), v.ref.begin() + c.train_begin, v.ref.begin() + c.train_end);
  }
  constexpr std::array kLearned = {Method::kImprovedElm, Method::kStandardElm, Method::kOurs};
  for (std::size_t mi = 0; mi < kLearned.size(); ++mi) {
    const Method m = kLearned[mi];
    std::function<void(int)> on_step;
    if (o.progress) {
      on_step = [&, m, mi](int step) {
        o.progress({axis, m, step, o.pso_iterations + 1,
                    axis * static_cast<int>(kLearned.size()) + static_cast<int>(mi),
                    axes * static_cast<int>(kLearned.size())});
      };
    }
    auto r = train_method(m, m == Method::kOurs ? ours_series : train_series, o, on_step);
    if (!r) return r.error();
    (m == Method::kImprovedElm   ? out.improved
     : m == Method::kStandardElm ? out.standard
                                 : out.ours) = std::move(r).value();
  }

  auto kalman = tune_kalman(kalman_raw, kalman_ref, kalman_options);
  if (!kalman) return Error{"Kalman: " + kalman.error().where, kalman.error().what};
  out.kalman = kalman.value();

  const model::AxisModel improved_model{out.axis, out.improved.model, {}};
  const model::AxisModel standard_model{out.axis, out.standard.model, {}};
  const model::AxisModel ours_model{out.axis, out.ours.model, {}};
  std::size_t scored = 0;
  for (const ConditionInput& c : conditions) scored += c.calibration_only ? 0 : 1;
  out.stats.assign(kAllMethods.size(), std::vector<model::training::ErrorStats>(scored));
  if (o.keep_series) {
    out.series.assign(kAllMethods.size(), std::vector<std::vector<double>>(scored));
  }
  std::size_t ci = 0;
  for (const ConditionInput& c : conditions) {
    if (c.calibration_only) continue;
    AxisView v = axis_of(*c.recording, axis);
    // Methods see the recording up to the end of its test rows; causal ones from sample 0.
    v.raw = v.raw.first(c.test_end);
    v.ref = v.ref.first(c.test_end);
    if (!v.temp.empty()) v.temp = v.temp.first(c.test_end);
    const std::size_t begin = c.test_begin;
    const auto test_ref = v.ref.subspan(begin);
    for (std::size_t mi = 0; mi < kAllMethods.size(); ++mi) {
      std::vector<double> estimate;
      switch (kAllMethods[mi]) {
        case Method::kRaw:
          estimate.assign(v.raw.begin() + begin, v.raw.end());
          break;
        case Method::kImprovedElm:
          estimate = compensate_series(improved_model, v.raw, v.temp);
          break;
        case Method::kStandardElm:
          estimate = compensate_series(standard_model, v.raw, v.temp);
          break;
        case Method::kOurs:
          estimate = compensate_series(ours_model, v.raw, v.temp);
          break;
        case Method::kKalman: {
          auto k = kalman_filter_series(v.raw.subspan(begin), out.kalman.noise);
          if (!k) return Error{"Kalman on " + c.name + ": " + k.error().where, k.error().what};
          estimate = std::move(k).value();
          break;
        }
        case Method::kWavelet: {
          auto w = wavelet_denoise(v.raw.subspan(begin));
          if (!w) return Error{"wavelet on " + c.name + ": " + w.error().where, w.error().what};
          estimate = std::move(w.value().signal_dps);
          break;
        }
      }
      if (estimate.size() == v.raw.size())
        estimate.erase(estimate.begin(), estimate.begin() + begin);
      out.stats[mi][ci] = score_series(estimate, test_ref);
      if (o.keep_series) out.series[mi][ci] = std::move(estimate);
    }
    ++ci;
  }
  return Done{};
}

}  // namespace

model::training::ErrorStats score_series(std::span<const double> estimate,
                                         std::span<const double> reference) {
  model::training::ErrorStats s;
  for (std::size_t i = 0; i < estimate.size(); ++i) {
    const double e = estimate[i] - reference[i];
    s.mse += e * e;
    s.mae += std::abs(e);
  }
  const double n = static_cast<double>(estimate.size());
  s.mse /= n;
  s.mae /= n;
  return s;
}

Expected<ExperimentResult> run_experiment(const std::vector<ConditionInput>& conditions,
                                          const ExperimentOptions& options) {
  bool any_training = false;
  ExperimentResult result;
  std::size_t axes = 0;
  for (const ConditionInput& c : conditions) {
    if (c.recording == nullptr || !c.recording->has_reference) {
      return Error{c.name, "needs a turntable reference (columns or --reference-rate)"};
    }
    if (axes == 0) axes = c.recording->axis_count();
    if (auto e = different_axes(c, axes)) return *e;
    const std::size_t n = c.recording->size();
    const std::string ranges = "training rows [" + std::to_string(c.train_begin) + ", " +
                               std::to_string(c.train_end) + ") and test rows [" +
                               std::to_string(c.test_begin) + ", " + std::to_string(c.test_end) +
                               ")";
    if (c.calibration_only) {
      if (c.train_begin >= c.train_end || c.train_end > n) {
        return Error{c.name, "a calibration run needs training rows within its " +
                                 std::to_string(n) + " samples"};
      }
      continue;
    }
    if (c.train_begin > c.train_end || c.train_end > n || c.test_begin >= c.test_end ||
        c.test_end > n) {
      return Error{c.name, ranges + " do not fit its " + std::to_string(n) + " samples"};
    }
    if (c.train_begin < c.train_end && c.test_begin < c.train_end && c.train_begin < c.test_end) {
      return Error{c.name, ranges + " overlap: a method would be scored on its training data"};
    }
    any_training = any_training || c.train_end > c.train_begin;
    result.conditions.push_back(c.name);
    result.test_samples.push_back(c.test_end - c.test_begin);
  }
  if (!any_training) return Error{"recordings", "none has training rows"};
  result.axes.resize(axes);
  for (std::size_t axis = 0; axis < axes; ++axis) {
    if (auto s = run_axis(conditions, options, static_cast<int>(axis), static_cast<int>(axes),
                          result.axes[axis]);
        !s) {
      return Error{"axis " + std::string(axis_name(axis)) + ": " + s.error().where, s.error().what};
    }
    for (const ConditionInput& c : conditions) {
      if (c.calibration_only) continue;
      result.axes[axis].floor_mse_dps2.push_back(
          c.recording->has_floor
              ? floor_mse_dps2(c.recording->floor_dps(axis), c.test_begin, c.test_end)
              : std::nullopt);
    }
  }
  return result;
}

Expected<model::training::TrainReport> train_method(
    Method method, std::span<const model::training::AxisSeries> train, const ExperimentOptions& o,
    const std::function<void(int step)>& on_swarm_step) {
  model::training::TrainOptions options;
  const char* what = "improved ELM";
  switch (method) {
    case Method::kImprovedElm:
      options.method = "improved-elm (paper preset)";
      break;
    case Method::kStandardElm:
      what = "standard ELM";
      options.method = "elm-sigmoid (paper preset, L searched)";
      options.search.activation = model::ActivationKind::kSigmoid;
      break;
    case Method::kOurs:
      what = "ours";
      options.method =
          "ours: " + std::to_string(o.ours_delay_taps) + "-tap correction ELM, hold-out PSO, Huber";
      options.layout.delay_taps = o.ours_delay_taps;
      options.search = model::training::ElmSearchOptions{};  // hold-out fitness, the paper's bounds
      options.search.residual = true;                        // learn the correction, not the rate
      options.refine = model::training::RefineOptions{};     // Huber, scale from the MAD
      break;
    default:
      return Error{std::string(to_string(method)), "is not a learned method"};
  }
  auto data = model::training::make_dataset(train, options.layout);
  if (!data)
    return Error{std::string(what) + " training set: " + data.error().where, data.error().what};
  options.search.pso.seed = o.seed;
  options.search.pso.iterations = o.pso_iterations;
  options.search.pso.swarm_size = o.swarm_size;
  options.search.elm_seed = o.seed;
  model::training::PsoBatchEvaluator evaluator = parallel_evaluator(o.threads);
  if (on_swarm_step) {
    // The swarm is evaluated once at initialisation and once per iteration.
    evaluator = [inner = std::move(evaluator), &on_swarm_step, step = 0](
                    const model::training::PsoObjective& objective,
                    std::span<const std::vector<double>> positions,
                    std::span<double> values) mutable {
      inner(objective, positions, values);
      on_swarm_step(++step);
    };
  }
  auto r = model::training::train_axis(data.value(), options, evaluator);
  if (!r) return Error{std::string(what) + ": " + r.error().where, r.error().what};
  return r;
}

Expected<model::AxisModelFile> train_model_file(
    Method method, const std::vector<ConditionInput>& conditions, const ExperimentOptions& options,
    const std::function<void(std::size_t axis, const model::training::TrainReport& report)>&
        on_axis,
    const std::function<void(std::size_t axis, int step)>& on_swarm_step) {
  if (conditions.empty() || conditions.front().recording == nullptr) {
    return Error{"recordings", "none given"};
  }
  const std::size_t axes = conditions.front().recording->axis_count();
  for (const ConditionInput& c : conditions) {
    if (c.recording == nullptr) return Error{c.name, "has no recording"};
    if (auto e = different_axes(c, axes)) return *e;
  }
  model::AxisModelFile file;
  for (std::size_t axis = 0; axis < axes; ++axis) {
    std::vector<model::training::AxisSeries> train;
    for (const ConditionInput& c : conditions) {
      if (c.train_end == c.train_begin) continue;
      const protocol::Recording& r = *c.recording;
      train.push_back({r.raw_dps(axis), r.temp_degC, r.ref_dps(axis), c.train_begin, c.train_end});
    }
    std::function<void(int)> on_step;
    if (on_swarm_step) on_step = [&on_swarm_step, axis](int step) { on_swarm_step(axis, step); };
    auto report = train_method(method, train, options, on_step);
    if (!report) {
      return Error{"axis " + std::string(axis_name(axis)) + ": " + report.error().where,
                   report.error().what};
    }
    if (on_axis) on_axis(axis, report.value());
    file.axes.push_back(
        {std::string(axis_name(axis)), report.value().model, report.value().summary});
  }
  return file;
}

model::AxisModelFile model_file_of(const ExperimentResult& result, Method method) {
  model::AxisModelFile file;
  for (const AxisResult& a : result.axes) {
    const model::training::TrainReport& r = method == Method::kOurs          ? a.ours
                                            : method == Method::kStandardElm ? a.standard
                                                                             : a.improved;
    file.axes.push_back({a.axis, r.model, r.summary});
  }
  return file;
}

}  // namespace gyrogate::calib
