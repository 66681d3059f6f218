#include "calib/evaluation/model_evaluation.hpp"

#include <memory>

#include <nlohmann/json.hpp>

#include "base/number_text.hpp"
#include "calib/evaluation/floor_metrics.hpp"
#include "model/axis_compensator.hpp"
#include "model/gyro_compensator.hpp"

namespace gyrogate::calib {

std::span<const double> recording_floor_dps(const protocol::Recording& r, std::size_t axis) {
  if (!r.has_floor) return {};
  return r.floor_dps(axis);
}

namespace {

struct Accumulator {
  std::size_t n = 0;
  double model_sq = 0.0, raw_sq = 0.0;
  void add(double model_err, double raw_err) {
    ++n;
    model_sq += model_err * model_err;
    raw_sq += raw_err * raw_err;
  }
  [[nodiscard]] PartScore score() const {
    if (n == 0) return {};
    return {n, model_sq / static_cast<double>(n), raw_sq / static_cast<double>(n)};
  }
};

// Compensated rates of every axis of `r` over rows [0, end), and whether each row was inside
// the envelope.
struct Compensated {
  std::vector<std::vector<double>> rate_dps;  // [axis][row]
  std::vector<bool> in_envelope;
};

// Rows [0, end) of raw[0..axes) through a schema-2 model, from the first row (temperature 0
// when `temp_degC` is empty).
Compensated compensate_gyro(const model::GyroModelFile& f,
                            std::span<const std::span<const double>> raw,
                            std::span<const double> temp_degC,
                            const std::array<std::span<const double>, 3>& acc_g, std::size_t end) {
  Compensated c;
  c.rate_dps.assign(raw.size(), std::vector<double>(end));
  c.in_envelope.assign(end, true);
  model::GyroCompensator comp(std::make_shared<const model::GyroModel>(f.model));
  std::array<double, 3> now{};
  for (std::size_t k = 0; k < end; ++k) {
    for (std::size_t a = 0; a < raw.size(); ++a) now[a] = raw[a][k];
    model::SensorContext context{temp_degC.empty() ? 0.0 : temp_degC[k]};
    context.has_acc = !acc_g[0].empty();
    for (std::size_t a = 0; context.has_acc && a < 3; ++a) context.acc_g[a] = acc_g[a][k];
    const model::GyroOutput out = comp.correct(now, context);
    for (std::size_t a = 0; a < raw.size(); ++a) c.rate_dps[a][k] = out.rate_dps[a];
    c.in_envelope[k] = out.in_envelope;
  }
  return c;
}

Compensated compensate(const AnyModelFile& m, const protocol::Recording& r, std::size_t end) {
  const std::size_t axes = r.axis_count();
  if (m.gyro) {
    std::array<std::span<const double>, 3> raw;
    for (std::size_t a = 0; a < axes; ++a) raw[a] = r.raw_dps(a);
    return compensate_gyro(*m.gyro, std::span(raw).first(axes), r.temp_degC, acc_columns(r), end);
  }
  Compensated c;
  c.rate_dps.assign(axes, std::vector<double>(end));
  c.in_envelope.assign(end, true);
  for (std::size_t a = 0; a < axes; ++a) {
    const model::AxisModel* am = m.per_axis->find(axis_name(a));
    const auto raw = std::span(r.raw_dps(a)).first(end);
    if (am == nullptr) {
      c.rate_dps[a].assign(raw.begin(), raw.end());
    } else {
      c.rate_dps[a] = compensate_series(*am, raw, std::span(r.temp_degC).first(end));
    }
  }
  return c;
}

}  // namespace

std::array<std::span<const double>, 3> acc_columns(const protocol::Recording& r) {
  if (!r.has_acc) return {};
  return {std::span<const double>(r.acc_x_g), std::span<const double>(r.acc_y_g),
          std::span<const double>(r.acc_z_g)};
}

Expected<std::vector<std::vector<double>>> compensate_axes(
    const AnyModelFile& m, std::span<const std::vector<double>> raw_dps,
    std::span<const double> temp_degC, const std::array<std::span<const double>, 3>& acc_g,
    std::vector<std::string>* raw_axes) {
  const std::size_t axes = raw_dps.size();
  const std::size_t n = axes == 0 ? 0 : raw_dps[0].size();
  std::vector<std::vector<double>> out;
  if (m.gyro) {
    // The gateway runs a schema-2 model over the first axes and passes any further one raw.
    const std::vector<std::string>& names = m.gyro->axis_names;
    bool prefix = names.size() <= axes;
    for (std::size_t a = 0; prefix && a < names.size(); ++a) prefix = names[a] == axis_name(a);
    if (!prefix) {
      return Error{"--model", "a schema-2 model of " + std::to_string(names.size()) +
                                  " axes for a recording of " + std::to_string(axes) +
                                  " (it applies to the gyro it was trained on)"};
    }
    const std::size_t modelled = names.size();
    std::array<std::span<const double>, 3> raw;
    for (std::size_t a = 0; a < modelled; ++a) raw[a] = raw_dps[a];
    out = std::move(
        compensate_gyro(*m.gyro, std::span(raw).first(modelled), temp_degC, acc_g, n).rate_dps);
    for (std::size_t a = modelled; a < axes; ++a) {
      out.push_back(raw_dps[a]);
      if (raw_axes != nullptr) raw_axes->emplace_back(axis_name(a));
    }
    return out;
  }
  for (std::size_t a = 0; a < axes; ++a) {
    const model::AxisModel* am = m.per_axis->find(axis_name(a));
    if (am == nullptr) {
      out.push_back(raw_dps[a]);
      if (raw_axes != nullptr) raw_axes->emplace_back(axis_name(a));
      continue;
    }
    out.push_back(compensate_series(*am, raw_dps[a], temp_degC));
  }
  return out;
}

namespace {

nlohmann::json part_json(const PartScore& p, const std::optional<double>& floor) {
  nlohmann::json j;
  j["samples"] = p.samples;
  j["model_mse_dps2"] = p.model_mse_dps2;
  j["raw_mse_dps2"] = p.raw_mse_dps2;
  if (floor && *floor > 0 && p.samples > 0) {
    j["model_mse_over_floor"] = p.model_mse_dps2 / *floor;
    j["raw_mse_over_floor"] = p.raw_mse_dps2 / *floor;
  }
  return j;
}

}  // namespace

Expected<std::vector<RecordingEvaluation>> evaluate_model_file(
    const AnyModelFile& m, const std::vector<ConditionInput>& conditions) {
  std::vector<RecordingEvaluation> out;
  for (const ConditionInput& c : conditions) {
    if (c.calibration_only) continue;
    const protocol::Recording& r = *c.recording;
    if (!r.has_reference) return Error{c.name, "needs a turntable reference"};
    const std::size_t axes = r.axis_count();
    if (m.gyro) {
      const std::vector<std::string>& names = m.gyro->axis_names;
      bool same = names.size() == axes;
      for (std::size_t a = 0; same && a < axes; ++a) same = names[a] == axis_name(a);
      if (!same) {
        return Error{c.name, "has " + std::to_string(axes) + " axes; the model's gyro has " +
                                 std::to_string(names.size()) +
                                 " (a schema-2 model applies to the gyro it was trained on)"};
      }
    }
    if (c.test_begin >= c.test_end || c.test_end > r.size()) {
      return Error{c.name, "has no test rows to score"};
    }
    const Compensated comp = compensate(m, r, c.test_end);
    RecordingEvaluation e{c.name, {}};
    for (std::size_t a = 0; a < axes; ++a) {
      Accumulator all, in, outside;
      const auto floor = recording_floor_dps(r, a);
      for (std::size_t k = c.test_begin; k < c.test_end; ++k) {
        const double ref = r.ref_dps(a)[k];
        const double me = comp.rate_dps[a][k] - ref, re = r.raw_dps(a)[k] - ref;
        all.add(me, re);
        (comp.in_envelope[k] ? in : outside).add(me, re);
      }
      AxisEvaluation ae{std::string(axis_name(a)), all.score(), in.score(), outside.score(), {}};
      if (!floor.empty()) ae.floor_mse_dps2 = floor_mse_dps2(floor, c.test_begin, c.test_end);
      e.axes.push_back(std::move(ae));
    }
    out.push_back(std::move(e));
  }
  if (out.empty())
    return Error{"recordings", "none has test rows (calibration runs are not scored)"};
  return out;
}

std::string model_evaluation_json(const std::string& model_path, int schema_version,
                                  const std::vector<RecordingEvaluation>& results) {
  nlohmann::json j;
  j["model"] = model_path;
  j["schema_version"] = schema_version;
  j["recordings"] = nlohmann::json::array();
  for (const RecordingEvaluation& e : results) {
    nlohmann::json rec;
    rec["name"] = e.name;
    rec["axes"] = nlohmann::json::array();
    for (const AxisEvaluation& a : e.axes) {
      nlohmann::json ax = part_json(a.all, a.floor_mse_dps2);
      ax["axis"] = a.axis;
      if (a.floor_mse_dps2) ax["floor_mse_dps2"] = *a.floor_mse_dps2;
      ax["in_envelope"] = part_json(a.in_envelope, a.floor_mse_dps2);
      ax["out_of_envelope"] = part_json(a.out_of_envelope, a.floor_mse_dps2);
      rec["axes"].push_back(ax);
    }
    j["recordings"].push_back(rec);
  }
  return j.dump(2) + "\n";
}

std::string model_evaluation_markdown(const std::vector<RecordingEvaluation>& results) {
  const auto g = [](double v) { return format_number("%.3g", v); };
  std::string s =
      "| recording | axis | samples | model MSE | raw MSE | in envelope | in: model MSE | "
      "out of envelope | out: model MSE | out: raw MSE | floor MSE | model / floor |\n"
      "|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const RecordingEvaluation& e : results) {
    for (const AxisEvaluation& a : e.axes) {
      const bool out = a.out_of_envelope.samples > 0;
      s += "| " + e.name + " | " + a.axis + " | " + std::to_string(a.all.samples) + " | " +
           g(a.all.model_mse_dps2) + " | " + g(a.all.raw_mse_dps2) + " | " +
           std::to_string(a.in_envelope.samples) + " | " +
           (a.in_envelope.samples > 0 ? g(a.in_envelope.model_mse_dps2) : "-") + " | " +
           std::to_string(a.out_of_envelope.samples) + " | " +
           (out ? g(a.out_of_envelope.model_mse_dps2) : "-") + " | " +
           (out ? g(a.out_of_envelope.raw_mse_dps2) : "-") + " | " +
           (a.floor_mse_dps2 ? g(*a.floor_mse_dps2) : "-") + " | " +
           (a.floor_mse_dps2 && *a.floor_mse_dps2 > 0 ? g(a.all.model_mse_dps2 / *a.floor_mse_dps2)
                                                      : "-") +
           " |\n";
    }
  }
  s += "\nMSE in (deg/s)^2 on each recording's test rows; \"in envelope\": samples inside the "
       "model's trained envelope (all of them for a schema-1 model).\n";
  return s;
}

}  // namespace gyrogate::calib
