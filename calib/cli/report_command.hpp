// `gyrocal report`: the methods evaluated on the recordings (calib/evaluation/experiment.hpp) and
// written as one self-contained HTML report (calib/report/report.hpp; needs gnuplot), with the
// Allan figure of --static and the lead filter of a schema-2 --model.
#pragma once

#include <optional>
#include <string>

#include "base/expected.hpp"
#include "calib/cli/command_streams.hpp"
#include "calib/cli/data_options.hpp"

namespace gyrogate::calib {

struct ReportCommand {
  DataOptions data;
  TrainingOptions training;
  std::string static_recording;     // --static: the Allan figure's recording
  std::string model;                // --model: a schema-2 model whose lead filter to draw
  std::string out = "report.html";  // --out
};

// Errors: a schema-1 --model, the model's, the recordings', the experiment's, the report's.
[[nodiscard]] Status run_report(const ReportCommand& command, CommandStreams io);

}  // namespace gyrogate::calib
