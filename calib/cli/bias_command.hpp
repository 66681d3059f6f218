// `gyrocal bias`: each axis' bias from a static recording (after --model's compensation, if
// given), with its 1-sigma uncertainty from the Allan deviation, as TOML trim lines and the Modbus
// holding registers to write, on `out`.
#pragma once

#include <optional>
#include <string>

#include "base/expected.hpp"
#include "calib/cli/command_streams.hpp"
#include "calib/recording/static_recording.hpp"

namespace gyrogate::calib {

struct BiasCommand {
  std::string recording;   // --recording
  ReadingOptions reading;  // the reading options
  std::string model;       // --model
};

// Errors: the recording's and the model's, a bias beyond the trim's range +-3.2767 deg/s.
[[nodiscard]] Status run_bias(const BiasCommand& command, CommandStreams io);

}  // namespace gyrogate::calib
