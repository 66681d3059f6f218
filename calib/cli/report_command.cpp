#include "calib/cli/report_command.hpp"

#include <algorithm>
#include <cstdio>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "base/axes.hpp"
#include "calib/cli/model_option.hpp"
#include "calib/evaluation/experiment.hpp"
#include "calib/evaluation/model_evaluation.hpp"
#include "calib/io/text_file.hpp"
#include "calib/recording/recording_file.hpp"
#include "calib/report/report.hpp"
#include "model/model_file.hpp"

namespace gyrogate::calib {
Status run_report(const ReportCommand& command, CommandStreams io) {
  const DataOptions& data_options = command.data;
  const std::string& static_recording = command.static_recording;
  const std::string& model_path = command.model;
  const std::string& out = command.out;
  // --model: a schema-2 model whose lead filter's dynamics the report draws (section 6).
  std::optional<model::GyroModelFile> gyro_model;
  if (!model_path.empty()) {
    auto any = load_model_file(model_path);
    if (!any) return any.error();
    if (!any.value().gyro) {
      return Error{"--model", model_path +
                                  " is a schema-1 model (one per axis, no lead "
                                  "filter): the report's dynamics need schema 2"};
    }
    gyro_model = std::move(any.value().gyro);
  }
  auto data = load_data(data_options);
  if (!data) return data.error();
  ExperimentOptions eo = command.training.experiment();
  eo.keep_series = true;
  auto result = run_experiment(data.value().conditions, eo);
  if (!result) return result.error();
  ReportInputs in;
  in.title = "gyrogate calibration report";
  in.experiment = &result.value();
  if (gyro_model) {
    in.lead = &gyro_model->model.lead;
    in.lead_axis_names = gyro_model->axis_names;
  }
  for (const ConditionInput& c : data.value().conditions) {
    if (c.calibration_only) continue;
    in.recordings.push_back(c.recording);
    in.test_begin.push_back(c.test_begin);
  }
  protocol::Recording still;
  if (!static_recording.empty()) {
    auto spec = parse_recording_spec(static_recording);
    if (!spec) return spec.error();
    auto rec = load_recording(spec.value());
    if (!rec) return rec.error();
    still = std::move(rec).value();
    auto fs_hz = sample_rate_hz(still);
    if (!fs_hz) return fs_hz.error();
    const model::AxisModelFile improved = model_file_of(result.value(), Method::kImprovedElm);
    for (std::size_t axis = 0; axis < std::min(still.axis_count(), improved.axes.size()); ++axis) {
      const auto& raw = still.raw_dps(axis);
      auto c = compare_allan(std::string(axis_name(axis)), raw,
                             compensate_series(improved.axes[axis], raw, still.temp_degC),
                             fs_hz.value());
      if (!c) return c.error();
      in.allan.push_back(std::move(c).value());
    }
    in.allan_source = static_recording + "; after = the improved ELM (the paper's model)";
  }
  auto html = render_report_html(in);
  if (!html) return html.error();
  if (auto s = save_text(out, html.value()); !s) return s.error();
  std::fprintf(io.out, "report: %s\n", out.c_str());
  return Done{};
}

}  // namespace gyrogate::calib
