// `gyrocal evaluate --model FILE`: a trained model file of either schema applied to recordings,
// scored per recording and axis, with the samples inside and outside the model's trained
// envelope counted and scored apart.
//
// Every recording is compensated from its first sample (so delay lines are primed as on the
// gateway) and scored on its test rows. Schema 2 (one model per gyro) runs through
// model::GyroCompensator, whose result says whether the sample was inside the envelope; schema 1
// (one model per axis, no envelope) through model::AxisCompensator, every sample counting as
// inside. An axis a schema-1 file has no model for is passed through (raw).
//
// The noise floor: when a recording carries floor columns (the part of each sample's error no
// memoryless calibration can remove, written by the simulator), its floor MSE is reported and
// every MSE also as a ratio to it; recording_floor_dps() is where they are read.
#pragma once

#include <cstddef>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "base/expected.hpp"
#include "calib/evaluation/experiment.hpp"
#include "model/any_model_file.hpp"
#include "model/model_file.hpp"

namespace gyrogate::calib {

// A model file of schema 1 or 2 and its one loader (model/any_model_file.hpp).
using model::AnyModelFile;
using model::parse_any_model_file;

// Samples of one part (all, inside or outside the envelope) and their MSEs [(deg/s)^2] (0 when
// there are none).
struct PartScore {
  std::size_t samples = 0;
  double model_mse_dps2 = 0.0;
  double raw_mse_dps2 = 0.0;
};

struct AxisEvaluation {
  std::string axis;  // "x", "y", "z"
  PartScore all, in_envelope, out_of_envelope;
  std::optional<double> floor_mse_dps2;  // with floor columns
};

struct RecordingEvaluation {
  std::string name;
  std::vector<AxisEvaluation> axes;
};

// The floor series of axis `axis` of `r`, or an empty span when the recording has none.
[[nodiscard]] std::span<const double> recording_floor_dps(const protocol::Recording& r,
                                                          std::size_t axis);

// Every axis of `raw_dps` (axes x, y(, z) in that order, equal lengths) compensated by `model`
// from the first sample, as the gateway would: a schema-2 model over all its axes at once (its
// axes must be exactly these), a schema-1 model axis by axis. `temp_degC` as long as the rates;
// acc_g the accelerometer's three columns of that length, or all empty (none: a residual that
// takes an acceleration is skipped, as by the gateway).

// An axis the model does not have (a schema-1 file without it, a schema-2 model of the first
// axes only: x, y of x, y, z) passes raw, as the gateway publishes it; its name is appended to
// *raw_axes (if not null) so that the caller can warn, as the gateway does.
// Errors: a schema-2 model whose axes are not the first of these (named).
[[nodiscard]] Expected<std::vector<std::vector<double>>> compensate_axes(
    const AnyModelFile& model, std::span<const std::vector<double>> raw_dps,
    std::span<const double> temp_degC, const std::array<std::span<const double>, 3>& acc_g,
    std::vector<std::string>* raw_axes = nullptr);

// The accelerometer columns of `r` (all three empty without them).
[[nodiscard]] std::array<std::span<const double>, 3> acc_columns(const protocol::Recording& r);

// Scores `model` on the test rows of every condition (calibration runs are skipped). Errors: a
// schema-2 model whose axes are not the recordings' ("x", "y"(, "z")), a recording without
// reference.
[[nodiscard]] Expected<std::vector<RecordingEvaluation>> evaluate_model_file(
    const AnyModelFile& model, const std::vector<ConditionInput>& conditions);

// The result as JSON (keys in docs/formats.md, "gyrocal evaluate --model") or as a Markdown table.
[[nodiscard]] std::string model_evaluation_json(const std::string& model_path, int schema_version,
                                                const std::vector<RecordingEvaluation>& results);
[[nodiscard]] std::string model_evaluation_markdown(
    const std::vector<RecordingEvaluation>& results);

}  // namespace gyrogate::calib
