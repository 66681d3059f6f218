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

namespace gyrogate::model {

inline constexpr std::string_view kModelFormat = "gyrogate-model";
inline constexpr int kModelSchemaVersion = 1;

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

struct ModelFile {
  std::vector<AxisModel> axes;

  // The model of `axis`, or nullptr if the file has none for it.
  [[nodiscard]] const AxisModel* find(std::string_view axis) const;
};

[[nodiscard]] std::string to_json(const ModelFile& file);
[[nodiscard]] Expected<ModelFile> parse_model_file(std::string_view text);

}  // namespace gyrogate::model
