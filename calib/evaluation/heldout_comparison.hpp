// Issue 15, point 6: the held-out comparison for one gyro preset, end to end on the simulator.
//   1. the lab's calibration run (scenario "calibration", calibration_seed);
//   2. every method tuned on it: ours (v2, calib/evaluation/gyro_model_training.hpp) and the
//   baselines
//      (calib/evaluation/heldout_baselines.hpp: the paper's improved ELM, ELM, Kalman, wavelet);
//   3. the nineteen held-out recordings (scenario "heldout", heldout_seed, another seed than the
//      calibration's), every method over each: MSE, its ratio to the floor, and the lag on the
//      sines (calib/evaluation/heldout_table.hpp), with the raw gyro beside them and ours' causal
//      floor (causal_floor_method) after ours.
// The demo prints it; tests assert on it.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "base/expected.hpp"
#include "calib/evaluation/gyro_model_training.hpp"
#include "calib/evaluation/heldout_baselines.hpp"
#include "calib/evaluation/heldout_table.hpp"
#include "model/training/lead_response.hpp"

namespace gyrogate::calib {

struct HeldOutComparisonOptions {
  std::string preset = "stim300";
  // The preset's nonlinear and environmental terms (SimulateRequest::errors): "all", "none" or
  // a list of terms.
  std::string errors = "all";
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
inline constexpr const char* kCausalFloorMethodName = "causal floor";

// The comparison as Markdown: held_out_markdown's tables, then ours over its causal floor per
// recording and axis, then ours' dynamics on the identified sensor (step response and magnitude,
// calib/evaluation/lead_response_report.hpp).
[[nodiscard]] std::string held_out_comparison_markdown(const HeldOutComparison& comparison);

// Errors name the step ("calibration run", "held-out recordings", "ours", a baseline).
[[nodiscard]] Expected<HeldOutComparison> run_held_out_comparison(
    const HeldOutComparisonOptions& options);

// A schema-2 model as a method of the held-out table: compensate_axes
// (calib/evaluation/model_evaluation.hpp), model::GyroCompensator over every sample from the
// recording's first, as the gateway runs it; the recording must have the model's axes.
[[nodiscard]] HeldOutMethod gyro_model_method(std::string name, const model::GyroModelFile& file);

// The causal floor of a schema-2 model as a method (an oracle): on each recording, the best causal
// lead filter of the model's length under the same contracts, on the sensor the model's training
// identified, designed on that recording itself against its reference through the model's
// linear stage (model::training::design_lead_filter), then the model with that lead filter in place
// of its own. What no causal linear filter of that length, held to the contracts, could beat on
// that recording; ours over it says how much of what is reachable ours reaches. A model without a
// lead filter (or without an identified sensor) is its own floor. `contracts` are those ours was
// trained under.
[[nodiscard]] HeldOutMethod causal_floor_method(
    std::string name, const model::GyroModelFile& file,
    const model::training::ResponseContracts& contracts);

}  // namespace gyrogate::calib
