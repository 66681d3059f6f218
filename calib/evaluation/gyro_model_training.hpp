// gyrocal's training of "ours" v2 (model/training/gyro_training.hpp) on the experiment's
// recordings: one model for the gyro, over every axis the recordings have, from the training
// rows of every condition that has them (calibration runs included).
#pragma once

#include <cstdint>
#include <optional>
#include <vector>

#include "base/expected.hpp"
#include "calib/evaluation/experiment.hpp"
#include "model/training/gyro_training.hpp"

namespace gyrogate::calib {

struct GyroModelTrainingOptions {
  std::uint64_t seed = 1;         // PSO and hidden-layer seed
  std::optional<int> iterations;  // PSO iterations of the final search (default: the trainer's)
  std::optional<int> swarm;       // its swarm size
  int rate_taps = 1;              // delay taps of each axis' raw rate offered to the residuals
  int lead_taps =
      model::training::GyroTrainOptions{}.lead_taps;  // taps of the lead filter (1: none)
  double lead_max_noise_gain = model::training::GyroTrainOptions{}.lead_max_noise_gain;
  // The lead filter's error bound over raw at every frequency (model::training::ResponseContracts);
  // 1 (the default) leaves the lead filter the identity.
  double lead_max_error_over_raw = model::training::ResponseContracts{}.max_error_over_raw;
  // K(T), the scale's temperature slope: nullopt as model::training::GyroTrainOptions (tried when
  // the temperatures vary, kept when it validates); true / false: fitted or not.
  std::optional<bool> scale_temperature;
  int threads = 0;  // PSO evaluation threads; 0: all cores
};

// Errors: no condition with training rows, recordings with different axes, a failing training.
[[nodiscard]] Expected<model::training::GyroTrainReport> train_gyro_model_file(
    const std::vector<ConditionInput>& conditions, const GyroModelTrainingOptions& options);

}  // namespace gyrogate::calib
