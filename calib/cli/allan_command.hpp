// `gyrocal allan`: the Allan deviation curve of each axis of a static recording, with its
// confidence intervals and the coefficients Q, N, B, K, R; with --model, of the compensated rate
// too, and the paper's Table 3 (before | after). Markdown, CSV (the curve) or JSON on `out`; notes
// on `err`.
#pragma once

#include <optional>
#include <string>

#include "base/expected.hpp"
#include "calib/cli/command_streams.hpp"
#include "calib/recording/static_recording.hpp"

namespace gyrogate::calib {

struct AllanCommand {
  std::string recording;            // --recording
  ReadingOptions reading;           // the reading options (calib/recording/static_recording.hpp)
  std::string model;                // --model
  std::string spacing = "octave";   // --spacing: octave or log
  std::optional<double> max_tau_s;  // --max-tau
  std::string format = "markdown";  // --format: markdown, csv or json
};

// Errors: an unknown --format or --spacing, a --max-tau not finite and > 0, the recording's and
// the model's, an axis too short for an Allan analysis.
[[nodiscard]] Status run_allan(const AllanCommand& command, CommandStreams io);

}  // namespace gyrogate::calib
