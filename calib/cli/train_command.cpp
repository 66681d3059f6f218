#include "calib/cli/train_command.hpp"

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "base/axes.hpp"
#include "base/number_text.hpp"
#include "calib/evaluation/lead_response_report.hpp"
#include "calib/io/text_file.hpp"
#include "model/model_file.hpp"

namespace gyrogate::calib {
namespace {

// Ours v2 (the default): one schema-2 model for the gyro
// (calib/evaluation/gyro_model_training.hpp).
Status run_train_gyro_model(const LoadedData& data, const TrainingOptions& t,
                            GyroModelTrainingOptions o, const std::string& out, CommandStreams io) {
  o.seed = t.seed;
  o.iterations = t.iterations;
  o.swarm = t.swarm;
  o.threads = t.threads;
  auto trained = train_gyro_model_file(data.conditions, o);
  if (!trained) return trained.error();
  const model::training::GyroTrainReport& r = trained.value();
  const model::GyroModelFile& file = r.file;
  std::string lead = "none";
  if (!file.model.lead.is_identity()) {
    lead = std::to_string(file.model.lead.taps) + " taps on";
    for (std::size_t a = 0; a < file.axis_names.size(); ++a) {
      if (r.lead && r.lead->kept[a]) lead += " " + file.axis_names[a];
    }
  }
  std::fprintf(
      io.out,
      "ours v2, %zu axes, %llu training samples; lead filter: %s; linear stage: bias degree %d\n",
      file.axis_names.size(), static_cast<unsigned long long>(file.training.samples), lead.c_str(),
      file.model.linear.bias_degree);
  for (std::size_t a = 0; a < file.axis_names.size(); ++a) {
    const auto& residual = file.model.residual[a];
    std::string what = "no residual network";
    if (residual) {
      const model::ElmModel& e = residual->elm;
      what = "residual ELM L = " + std::to_string(e.hidden_neurons()) +
             ", a = " + format_number("%.4g", e.activation.a) +
             ", b = " + format_number("%.4g", e.activation.b) +
             ", c = " + format_number("%.4g", e.activation.c) +
             ", inputs: " + residual->inputs.describe(file.axis_names);
    }
    std::fprintf(
        io.out,
        "axis %s: %s; training MSE %.3g (deg/s)^2 (lead filter and linear stage alone %.3g)\n",
        file.axis_names[a].c_str(), what.c_str(), r.training_error[a].mse,
        r.linear_training_error[a].mse);
  }
  // What the lead filter does to a servo loop (the contracts of model/training/lead_response),
  // and why an axis whose lag was identified keeps the identity.
  model::training::ResponseContracts contracts;
  contracts.max_error_over_raw = o.lead_max_error_over_raw;
  std::fputs(lead_response_text(file.model.lead, file.axis_names, contracts).c_str(), io.out);
  if (r.lead) {
    for (std::size_t a = 0; a < file.axis_names.size(); ++a) {
      if (!r.lead->kept[a] && !file.model.lead.sensor[a].none()) {
        std::fprintf(io.out, "axis %s: lead filter the identity: %s\n", file.axis_names[a].c_str(),
                     r.lead->why[a].c_str());
      }
    }
  }
  if (file.trained_only_on_constant_rates) {
    std::fprintf(io.err,
                 "gyrocal: warning: the training recordings hold only constant rates: the model "
                 "has never seen motion (its file says so: trained_only_on_constant_rates)\n");
  }
  if (auto s = save_text(out, model::to_json(file)); !s) return s.error();
  std::fprintf(io.out, "model file: %s (schema 2)\n", out.c_str());
  return Done{};
}

}  // namespace

Status run_train(const TrainCommand& command, CommandStreams io) {
  const DataOptions& data_options = command.data;
  const TrainingOptions& t = command.training;
  const std::string& method = command.method;
  const std::string& out = command.out;
  // "ours" is v2; the schema-1 methods keep their experiment keys, ours v1 as "ours_v1".
  std::optional<Method> per_axis;
  if (method == "ours_v1") {
    per_axis = Method::kOurs;
  } else if (method != "ours") {
    auto m = parse_method(method);
    if (!m || m.value() == Method::kOurs) {
      return Error{"--method",
                   "unknown method '" + method + "' (known: ours, ours_v1, improved_elm, elm)"};
    }
    per_axis = m.value();
  }
  auto data = load_data(data_options);
  if (!data) return data.error();
  if (!per_axis) return run_train_gyro_model(data.value(), t, command.ours, out, io);
  const auto print_axis = [io](std::size_t axis, const model::training::TrainReport& report) {
    const model::ElmModel& e = report.model;
    std::fprintf(io.out,
                 "axis %s: %s, L = %d, a = %.6g, b = %.6g, c = %.6g, %d taps; training MAE %.3g "
                 "deg/s, MSE %.3g (deg/s)^2 on %lld samples\n",
                 std::string(axis_name(axis)).c_str(), report.summary.method.c_str(),
                 e.hidden_neurons(), e.activation.a, e.activation.b, e.activation.c,
                 e.layout.delay_taps, report.training_error.mae, report.training_error.mse,
                 static_cast<long long>(report.summary.samples));
  };
  // Every axis of the recordings (load_data checked that they all have the same).
  auto trained = train_model_file(*per_axis, data.value().conditions, t.experiment(), print_axis);
  if (!trained) return trained.error();
  const model::AxisModelFile& file = trained.value();
  if (auto s = save_text(out, model::to_json(file)); !s) return s.error();
  std::fprintf(io.out, "model file: %s\n", out.c_str());
  return Done{};
}

}  // namespace gyrogate::calib
