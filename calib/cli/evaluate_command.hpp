// `gyrocal evaluate`: the methods trained and scored on the recordings' test rows, the paper's
// Table 1 (MAE, MSE) as Markdown, CSV or JSON; or, with --model, one trained model file (schema 1
// or 2) scored inside and outside its envelope (calib/evaluation/model_evaluation.hpp). The table
// goes to `out` or to --out.
#pragma once

#include <optional>
#include <string>

#include "base/expected.hpp"
#include "calib/cli/command_streams.hpp"
#include "calib/cli/data_options.hpp"

namespace gyrogate::calib {

struct EvaluateCommand {
  DataOptions data;
  TrainingOptions training;
  std::string format = "markdown";    // --format
  std::string out;                    // --out; empty: `out`
  std::string save_model;             // --save-model
  std::string model_method = "ours";  // --model-method
  std::string model;                  // --model: score this file instead of training
};

// Errors: an unknown --format or --model-method, the recordings', the model file's, the files'.
[[nodiscard]] Status run_evaluate(const EvaluateCommand& command, CommandStreams io);

}  // namespace gyrogate::calib
