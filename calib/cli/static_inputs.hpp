// The static recording of `gyrocal allan` and `gyrocal bias` and their optional --model, read and
// checked together: a model needs the temperature column, and the recording's axes must be
// x, y(, z) in order. Reads the files; warns on `err` of an axis the model has none for.
#pragma once

#include <array>
#include <cstdio>
#include <optional>
#include <string>
#include <vector>

#include "base/expected.hpp"
#include "calib/recording/static_recording.hpp"
#include "model/any_model_file.hpp"

namespace gyrogate::calib {

struct StaticInputs {
  std::optional<model::AnyModelFile> model;
  StaticRecording recording;
  // Per axis of has_axis, the rates after the model (empty without one).
  std::array<std::vector<double>, 3> compensated;
};

[[nodiscard]] Expected<StaticInputs> read_static_inputs(const std::string& recording,
                                                        const ReadingOptions& reading,
                                                        const std::string& model_path,
                                                        std::FILE* err);

}  // namespace gyrogate::calib
