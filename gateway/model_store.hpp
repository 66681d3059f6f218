// The gateway's current compensation models, loaded from the model file written by gyrocal.
//
// Two kinds of file (docs/formats.md):
// - schema 1: one model per axis (model/model_file.hpp AxisModelFile): compensator(axis) gives each
//   axis' compensator, gyro_compensator() has no model.
// - schema 2: one model per gyro over all of its axes (GyroModelFile): gyro_compensator() gives
//   it, compensator(axis) is bypass for every axis. The model's axes must be the frame's first
//   ones in the order x, y, z (a model of x, y on a three-axis gyro leaves z raw); a model with
//   more axes than the gyro's frame, or other names, is refused.
//
// load() reads and validates the whole file before anything changes: an unreadable, truncated,
// malformed or non-finite file is refused with the reason, the previous models stay in use and
// last_error() says why (the status bit "model reload failed" comes from it). Not thread-safe:
// the gateway's control thread owns it (gateway/gateway.hpp).
#pragma once

#include <cstddef>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>

#include "base/expected.hpp"
#include "model/any_model_file.hpp"
#include "model/axis_compensator.hpp"
#include "model/gyro_compensator.hpp"
#include "model/model_file.hpp"

namespace gyrogate::gateway {

class ModelStore {
 public:
  // Loads `path` for a gyro whose frame has `frame_axes` rate axes (1 to 3); on failure keeps
  // what was loaded before. Returns the error, if any.
  Status load(const std::filesystem::path& path, std::size_t frame_axes = 3);

  // A compensator for `axis` ("x", "y", "z"): the schema-1 file's, or bypass when no model is
  // loaded, the file has none (or a bypass entry) for that axis, or the file is schema 2. Each
  // call gives a fresh delay line.
  [[nodiscard]] model::AxisCompensator compensator(std::string_view axis) const;
  // The schema-2 file's model over the first gyro_axes() axes (a fresh delay line), or one
  // without a model.
  [[nodiscard]] model::GyroCompensator gyro_compensator() const;
  // Axes of the schema-2 model (0 for none or a schema-1 file).
  [[nodiscard]] std::size_t gyro_axes() const;

  [[nodiscard]] bool loaded() const { return file_ != nullptr || gyro_file_ != nullptr; }
  // The schema-2 file in use, or nullptr (none, or a schema-1 file).
  [[nodiscard]] const model::GyroModelFile* gyro_file() const { return gyro_file_.get(); }
  // The loaded file has a model (not a bypass entry) for `axis`.
  [[nodiscard]] bool has_axis(std::string_view axis) const;
  // A schema-2 file whose training data held only constant rates (the model never saw motion).
  [[nodiscard]] bool trained_only_on_constant_rates() const;
  [[nodiscard]] const std::optional<Error>& last_error() const { return last_error_; }
  // Identity of the loaded file: "<file name> (<method of axis x, or of the gyro model>)",
  // empty when none.
  [[nodiscard]] const std::string& identity() const { return identity_; }
  [[nodiscard]] std::uint32_t generation() const { return generation_; }  // +1 per good load

 private:
  std::shared_ptr<const model::AxisModelFile> file_;       // schema 1
  std::shared_ptr<const model::GyroModelFile> gyro_file_;  // schema 2
  std::optional<Error> last_error_;
  std::string identity_;
  std::uint32_t generation_ = 0;
};

}  // namespace gyrogate::gateway
