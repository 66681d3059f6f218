// The one loader of model files: a document of either schema (model/model_file.hpp), told apart
// by its schema_version. What the gateway loads (gateway/model_store.hpp) and what gyrocal
// evaluates (calib/evaluation/model_evaluation.hpp) come through here, and the model_file fuzz
// target exercises it (tests/fuzz).
#pragma once

#include <optional>
#include <string_view>

#include "base/expected.hpp"
#include "model/model_file.hpp"

namespace gyrogate::model {

// A model file of schema 1 (one model per axis) or 2 (one model per gyro): exactly one is set.
struct AnyModelFile {
  std::optional<AxisModelFile> per_axis;  // schema 1
  std::optional<GyroModelFile> gyro;      // schema 2
  [[nodiscard]] int schema_version() const { return gyro ? 2 : 1; }
};

// Parses either schema. Errors name the JSON path of the schema the document declares; a
// document of neither: "schema_version: version N is not supported (this build reads versions
// 1 and 2)" (or the format's or the JSON's own error).
[[nodiscard]] Expected<AnyModelFile> parse_any_model_file(std::string_view text);

// The file of either schema as text (to_json of the one set).
[[nodiscard]] std::string to_json(const AnyModelFile& file);

}  // namespace gyrogate::model
