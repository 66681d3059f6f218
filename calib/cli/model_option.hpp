// --model of evaluate, allan, bias and report: a model file of either schema, read and parsed.
// Reads the file.
#pragma once

#include <optional>
#include <string>

#include "base/expected.hpp"
#include "model/any_model_file.hpp"

namespace gyrogate::calib {

// Errors: the file cannot be read ("PATH: cannot be opened for reading"), or its text is no model
// file ("PATH: WHERE: WHAT", the parser's place inside the file).
[[nodiscard]] Expected<model::AnyModelFile> load_model_file(const std::string& path);

// The same for an optional --model: an empty path is no model.
[[nodiscard]] Expected<std::optional<model::AnyModelFile>> load_model_option(
    const std::string& path);

}  // namespace gyrogate::calib
