// Issue 15, point 6: the held-out comparison for one gyro preset, end to end on the simulator.
//   1. the lab's calibration run (scenario "calibration", calibration_seed);
//   2. every method tuned on it: ours (v2, calib/gyro_model_training.hpp) and the baselines
//      (calib/heldout_baselines.hpp: the paper's improved ELM, ELM, Kalman, wavelet);
//   3. the fourteen held-out recordings (scenario "heldout", heldout_seed, another seed than the
//      calibration's), every method over each: MSE, its ratio to the floor, and the lag on the
//      sines (calib/heldout_table.hpp), with the raw gyro beside them.
// The demo prints it; tests assert on it.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "base/expected.hpp"
#include "calib/gyro_model_training.hpp"
#include "calib/heldout_baselines.hpp"
#include "calib/heldout_table.hpp"

namespace gyrogate::calib {

struct HeldOutComparisonOptions {
  std::string preset = "stim300";
  std::uint64_t calibration_seed = 3;
  std::uint64_t heldout_seed = 7;
  double sample_rate_hz = 2000.0;
  BaselineOptions baselines;
  GyroModelTrainingOptions ours;
};

struct HeldOutComparison {
  std::vector<HeldOutRow> rows;     // held_out_table's, methods raw, baselines, ours
  model::GyroModelFile ours_model;  // as trained on the calibration run
};

inline constexpr const char* kOursV2MethodName = "ours";

// Errors name the step ("calibration run", "held-out recordings", "ours", a baseline).
[[nodiscard]] Expected<HeldOutComparison> run_held_out_comparison(
    const HeldOutComparisonOptions& options);

// A schema-2 model as a method of the held-out table: compensate_axes (calib/model_evaluation.hpp),
// model::GyroCompensator over every sample from the recording's first, as the gateway runs it;
// the recording must have the model's axes.
[[nodiscard]] HeldOutMethod gyro_model_method(std::string name, const model::GyroModelFile& file);

}  // namespace gyrogate::calib
