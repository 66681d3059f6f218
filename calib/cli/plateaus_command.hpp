// `gyrocal plateaus`: the constant-rate plateaus of one long turntable run
// (calib/recording/plateau_detection.hpp), listed on `err` and printed on `out` as a turntable
// plan for --plan.
#pragma once

#include <optional>
#include <string>

#include "base/expected.hpp"
#include "calib/cli/command_streams.hpp"
#include "calib/recording/static_recording.hpp"

namespace gyrogate::calib {

struct PlateausCommand {
  std::string recording;        // --recording
  ReadingOptions reading;       // the import options and --rate-hz
  double settle_s = 1.0;        // --settle: settle_s of the plan printed
  double min_duration_s = 2.0;  // --min-duration: the shortest plateau
};

// Errors: the recording's, its timing's, no plateau ("FILE: has no plateau of 2 s or longer").
[[nodiscard]] Status run_plateaus(const PlateausCommand& command, CommandStreams io);

}  // namespace gyrogate::calib
