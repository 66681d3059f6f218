#include "calib/cli/data_options.hpp"

#include <algorithm>
#include <exception>
#include <filesystem>
#include <stdexcept>
#include <utility>

#include "calib/io/text_file.hpp"
#include "calib/recording/recording_file.hpp"
#include "calib/recording/turntable_plan.hpp"

namespace gyrogate::calib {
namespace {

namespace fs = std::filesystem;

// "A:B" -> [A, B)
Expected<std::pair<std::size_t, std::size_t>> parse_range(const std::string& text) {
  const auto colon = text.find(':');
  try {
    if (colon == std::string::npos) throw std::invalid_argument("no colon");
    std::size_t used = 0;
    const std::size_t a = std::stoul(text.substr(0, colon), &used);
    const std::string rest = text.substr(colon + 1);
    const std::size_t b = std::stoul(rest, &used);
    if (used != rest.size() || a >= b) throw std::invalid_argument("order");
    return std::pair{a, b};
  } catch (const std::exception&) {
    return Error{text, "expected a sample range FIRST:END with FIRST < END"};
  }
}

std::string stem(const fs::path& p) { return p.stem().string(); }

// --reference-rate or --reference, for recordings named without @RATES.
Expected<std::optional<AxisRates>> default_reference(const DataOptions& o) {
  if (o.reference_rate_dps && !o.reference_axes.empty()) {
    return Error{"--reference", "and --reference-rate both given: use one of them"};
  }
  if (o.reference_rate_dps) {
    const double v = *o.reference_rate_dps;
    return std::optional<AxisRates>{AxisRates{{v, v, v}}};
  }
  if (o.reference_axes.empty()) return std::optional<AxisRates>{};
  auto r = parse_axis_rates(o.reference_axes, "--reference");
  if (!r) return r.error();
  return std::optional<AxisRates>{r.value()};
}

// A recording for training: gyrogate's own format read strictly, or (with import options) any
// gyro CSV through the column mapping; then the constant reference, if any.
Expected<protocol::Recording> load_training_recording(const RecordingSpec& spec,
                                                      const ReadingOptions& reading) {
  const bool import = !reading.columns.empty() || reading.rate_unit != "deg/s" ||
                      reading.time_unit != "s" || reading.from_s || reading.to_s;
  if (!import) return load_recording(spec);
  auto imported = read_gyro_recording(spec.path.string(), reading);
  if (!imported) return imported.error();
  auto r = to_recording(imported.value(), "training");
  if (!r) return r.error();
  if (!imported.value().has_reference() || !r.value().has_reference) {
    r.value().has_reference = false;
    r.value().ref_x_dps.clear();
    r.value().ref_y_dps.clear();
    r.value().ref_z_dps.clear();
  }
  if (spec.reference) {
    if (auto s = apply_constant_reference(r.value(), *spec.reference, spec.path.string()); !s) {
      return s.error();
    }
  }
  return r;
}

}  // namespace

Expected<LoadedData> load_data(const DataOptions& o) {
  LoadedData d;
  const std::size_t total = o.recordings.size() + o.holdouts.size() + o.calibration_runs.size();
  if (total == 0) return Error{"--recording", "is required (or --holdout, --calibration-run)"};
  std::optional<TurntablePlan> plan;
  if (!o.plan.empty()) {
    auto text = load_text(o.plan);
    if (!text) return text.error();
    auto parsed = parse_turntable_plan(text.value(), o.plan);
    if (!parsed) return parsed.error();
    plan = std::move(parsed).value();
  }
  std::optional<std::pair<std::size_t, std::size_t>> train_range, test_range;
  if (!o.train_range.empty()) {
    auto r = parse_range(o.train_range);
    if (!r) return Error{"--train-range " + r.error().where, r.error().what};
    train_range = r.value();
  }
  if (!o.test_range.empty()) {
    auto r = parse_range(o.test_range);
    if (!r) return Error{"--test-range " + r.error().where, r.error().what};
    test_range = r.value();
  }
  for (std::size_t i = 0; i < total; ++i) {
    const std::size_t n_main = o.recordings.size(), n_hold = o.holdouts.size();
    const bool holdout = i >= n_main && i < n_main + n_hold;
    const bool calibration = i >= n_main + n_hold;
    const std::string& text = calibration ? o.calibration_runs[i - n_main - n_hold]
                              : holdout   ? o.holdouts[i - n_main]
                                          : o.recordings[i];
    auto spec = parse_recording_spec(text);
    if (!spec) return spec.error();
    if (!spec.value().reference) {
      auto given = default_reference(o);
      if (!given) return given.error();
      spec.value().reference = given.value();
    }
    auto rec = load_training_recording(spec.value(), o.reading);
    if (!rec) return rec.error();
    // The pieces this recording gives: itself, or with --plan each segment of a main recording.
    std::vector<std::pair<std::string, protocol::Recording>> pieces;
    if (plan && !holdout && !calibration) {
      auto runs = apply_turntable_plan(rec.value(), *plan, text);
      if (!runs) return runs.error();
      for (PlannedRun& run : runs.value()) {
        pieces.emplace_back(stem(spec.value().path) + "_" + run.name, std::move(run.recording));
      }
    } else {
      pieces.emplace_back(stem(spec.value().path), std::move(rec).value());
    }
    for (auto& [name, piece] : pieces) {
      if (!d.recordings.empty() && piece.axis_count() != d.recordings.front().axis_count()) {
        return Error{text, "has " + std::to_string(piece.axis_count()) + " axes, the first " +
                               "recording " + std::to_string(d.recordings.front().axis_count()) +
                               ": all recordings need the same axes"};
      }
      if (!piece.has_reference) {
        return Error{text,
                     "has no reference columns: give PATH@RATE, PATH@x=RATE,y=RATE,z=RATE, "
                     "--reference-rate, --reference or --plan"};
      }
      d.recordings.push_back(std::move(piece));
      const protocol::Recording& r = d.recordings.back();
      ConditionInput c{name, &r, 0, 0, 0, r.size()};
      if (calibration) {
        c.train_end = r.size();
        c.calibration_only = true;
        d.conditions.push_back(c);
        continue;
      }
      if (!holdout) {
        c.train_begin = train_range ? train_range->first : 0;
        c.train_end = train_range ? train_range->second : std::min(o.train_first, r.size());
        c.test_begin = c.train_end;
      }
      if (test_range) {
        c.test_begin = test_range->first;
        c.test_end = test_range->second;
      }
      d.conditions.push_back(c);
    }
  }
  return d;
}

ExperimentOptions TrainingOptions::experiment() const {
  ExperimentOptions e;
  e.seed = seed;
  e.pso_iterations = iterations.value_or(100);
  e.swarm_size = swarm.value_or(20);
  e.ours_delay_taps = delay_taps;
  e.threads = threads;
  return e;
}

Expected<Method> parse_method(const std::string& name) {
  for (Method m : {Method::kImprovedElm, Method::kStandardElm, Method::kOurs}) {
    if (name == method_key(m)) return m;
  }
  return Error{"--method", "unknown method '" + name + "' (known: improved_elm, elm, ours)"};
}

}  // namespace gyrogate::calib
