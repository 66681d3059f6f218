// The model file: one compensation model per gyro axis, as JSON.
//
//   {
//     "format": "gyrogate-model", "schema_version": 1,
//     "axes": [
//       { "axis": "x", "kind": "elm",
//         "input": {"delay_taps": 1, "temperature": false},
//         "activation": {"kind": "improved", "a": 9.28, "b": 3.64, "c": -0.93},
//         "normalisation": {"input_offset": [..d], "input_scale": [..d],
//                           "target_offset": t0, "target_scale": t1},
//         "input_weights": [[..d], ..L rows], "hidden_biases": [..L],
//         "output_weights": [..L], "has_output_bias": true, "output_bias": b,
//         "seed": 1, "ridge": 0.0,
//         "training": {"method": "...", "samples": N, "mse_dps2": .., "mae_dps": ..,
//                      "fitness_mse_dps2": .., "convergence_mse_dps2": [..], "notes": "..."} },
//       { "axis": "y", "kind": "bypass" }
//     ]
//   }
//
// Numbers are written in the shortest form that reads back to the same double, so a
// load-save round trip is bit-exact, and keys keep a fixed order, so the same model always gives
// the same bytes. Loading checks everything (format, schema version, every key present and of its
// type, no unknown key, shapes, finite values, known activation, unique axis names) and either
// returns a complete model file or an error naming the JSON path and the problem; nothing is
// half-loaded. The loader takes text: reading the file is the caller's business.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "base/expected.hpp"
#include "model/elm.hpp"
#include "model/gyro_model.hpp"

namespace gyrogate::model {

inline constexpr std::string_view kModelFormat = "gyrogate-model";
inline constexpr int kAxisModelSchemaVersion = 1;

// How the model was made; informative, not needed to evaluate it.
struct TrainingSummary {
  std::string method;
  std::uint64_t samples = 0;
  double mse_dps2 = 0.0;                     // training-set MSE [(deg/s)^2]
  double mae_dps = 0.0;                      // training-set MAE [deg/s]
  double fitness_mse_dps2 = 0.0;             // best search fitness
  std::vector<double> convergence_mse_dps2;  // best fitness per PSO iteration
  std::string notes;

  friend bool operator==(const TrainingSummary&, const TrainingSummary&) = default;
};

struct AxisModel {
  std::string axis;             // "x", "y", ...
  std::optional<ElmModel> elm;  // nullopt: bypass (output = input)
  TrainingSummary training;
};

struct AxisModelFile {
  std::vector<AxisModel> axes;

  // The model of `axis`, or nullptr if the file has none for it.
  [[nodiscard]] const AxisModel* find(std::string_view axis) const;
};

[[nodiscard]] std::string to_json(const AxisModelFile& file);
// Schema 1 only (a schema-2 document is rejected at "schema_version", as any other version).
[[nodiscard]] Expected<AxisModelFile> parse_axis_model_file(std::string_view text);

// Schema 2: one model per gyro (model/gyro_model.hpp), over all of its axes.
//
//   {
//     "format": "gyrogate-model", "schema_version": 2,
//     "gyro": {
//       "axes": ["x", "y", "z"],
//       "linear": {"bias_degree": p, "reference_temp_degC": t,
//                  "bias_dps": [[..p+1], ..n], "scale_matrix": [[..n], ..n],
//                  "quadratic_per_dps": [..n],
//                  "scale_temp_per_degC": [..n]},   (optional, K(T); absent: 0)
//       "residuals": [ {"axis": "x", "inputs": {"rate_taps": [..n], "temperature": true},
//                       "activation": .., "normalisation": .., "input_weights": ..,
//                       "hidden_biases": .., "output_weights": .., "has_output_bias": ..,
//                       "output_bias": .., "residual": false, "seed": .., "ridge": ..} ],
//       "envelope": {"rate_range_dps": [[lo, hi], ..n], "temperature": true,
//                    "temp_range_degC": [lo, hi], "margin_fraction": 0.05,
//                    "min_rate_margin_dps": 0.5, "min_temp_margin_degC": 2},
//       "trained_only_on_constant_rates": false,
//       "training": { the schema-1 training block }
//     }
//   }
//
// The residual's ELM keys are schema 1's from "activation" on (its input layout follows from
// "inputs"). Same number style, key order and checks as schema 1. gyrocal train writes schema 2
// by default (ours v2); the gateway and gyrocal read it (and schema 1).
inline constexpr int kGyroModelSchemaVersion = 2;

struct GyroModelFile {
  std::vector<std::string> axis_names;  // one per axis of the model, unique, non-empty
  GyroModel model;
  // The training data held only constant rates: the model has never seen motion.
  bool trained_only_on_constant_rates = false;
  TrainingSummary training;
};

[[nodiscard]] std::string to_json(const GyroModelFile& file);
[[nodiscard]] Expected<GyroModelFile> parse_gyro_model_file(std::string_view text);

}  // namespace gyrogate::model
