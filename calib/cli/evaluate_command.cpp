#include "calib/cli/evaluate_command.hpp"

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "calib/cli/model_option.hpp"
#include "calib/evaluation/lead_response_report.hpp"
#include "calib/evaluation/model_evaluation.hpp"
#include "calib/evaluation/results_table.hpp"
#include "calib/io/text_file.hpp"
#include "model/model_file.hpp"

namespace gyrogate::calib {
namespace {

// evaluate --model: a trained model file (schema 1 or 2) scored on the recordings' test rows.
Status run_evaluate_model(const DataOptions& data_options, const std::string& model_path,
                          const std::string& format_name, const std::string& out,
                          CommandStreams io) {
  if (format_name != "markdown" && format_name != "json") {
    return Error{"--format", "with --model: markdown or json, got '" + format_name + "'"};
  }
  auto model = load_model_file(model_path);
  if (!model) return model.error();
  auto data = load_data(data_options);
  if (!data) return data.error();
  auto results = evaluate_model_file(model.value(), data.value().conditions);
  if (!results) return results.error();
  std::string table =
      format_name == "json"
          ? model_evaluation_json(model_path, model.value().schema_version(), results.value())
          : model_evaluation_markdown(results.value());
  // A schema-2 model's dynamics on the sensor its training identified.
  if (const auto& gyro = model.value().gyro) {
    if (format_name == "json") {
      nlohmann::json j = nlohmann::json::parse(table);
      j["dynamics"] = lead_response_json(gyro->model.lead, gyro->axis_names);
      table = j.dump(2) + "\n";
    } else {
      table += "\nDynamics of the lead filter on the identified sensor (ours / raw):\n\n" +
               lead_response_markdown(gyro->model.lead, gyro->axis_names);
    }
  }
  if (out.empty()) {
    std::fputs(table.c_str(), io.out);
  } else if (auto s = save_text(out, table); !s) {
    return s.error();
  }
  return Done{};
}

}  // namespace

Status run_evaluate(const EvaluateCommand& command, CommandStreams io) {
  const DataOptions& data_options = command.data;
  const std::string& format_name = command.format;
  const std::string& out = command.out;
  if (!command.model.empty())
    return run_evaluate_model(data_options, command.model, format_name, out, io);
  const TrainingOptions& t = command.training;
  const std::string& save_model = command.save_model;
  TableFormat format{};
  if (!parse_table_format(format_name, &format)) {
    return Error{"--format", "unknown format '" + format_name + "' (known: markdown, csv, json)"};
  }
  auto method = parse_method(command.model_method);
  if (!method) return method.error();
  auto data = load_data(data_options);
  if (!data) return data.error();
  auto result = run_experiment(data.value().conditions, t.experiment());
  if (!result) return result.error();
  const std::string text = format_results(result.value(), format);
  if (out.empty()) {
    std::fputs(text.c_str(), io.out);
  } else if (auto s = save_text(out, text); !s) {
    return s.error();
  }
  if (!save_model.empty()) {
    if (auto s =
            save_text(save_model, model::to_json(model_file_of(result.value(), method.value())));
        !s) {
      return s.error();
    }
  }
  return Done{};
}

}  // namespace gyrogate::calib
