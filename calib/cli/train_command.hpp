// `gyrocal train`: a compensation model trained on the recordings and written as a model file:
// ours (the default, one schema-2 model for the gyro, calib/evaluation/gyro_model_training.hpp),
// ours_v1, improved_elm or elm (schema 1, one model per axis). What was trained goes to `out`.
#pragma once

#include <optional>
#include <string>

#include "base/expected.hpp"
#include "calib/cli/command_streams.hpp"
#include "calib/cli/data_options.hpp"
#include "calib/evaluation/gyro_model_training.hpp"

namespace gyrogate::calib {

struct TrainCommand {
  DataOptions data;
  TrainingOptions training;
  std::string method = "ours";    // --method
  GyroModelTrainingOptions ours;  // ours' own options (seed and search: training)
  std::string out;                // --out: the model file (JSON)
};

// Errors: an unknown --method, the recordings' (load_data), the training's, the file's.
[[nodiscard]] Status run_train(const TrainCommand& command, CommandStreams io);

}  // namespace gyrogate::calib
