// `gyrocal simulate`: the recordings of a scenario (calib/sim/simulate_request.hpp) written as CSV
// (a directory for a set) and/or sent as gyro frames to a tty or a pseudo-terminal created here
// (calib/stream/). Streaming installs SIGINT/SIGTERM handlers that end the stream (exit code 0).
#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include "base/expected.hpp"
#include "calib/cli/command_streams.hpp"
#include "calib/sim/simulate_request.hpp"

namespace gyrogate::calib {

// Where `simulate` sends frames instead of (or besides) writing a CSV file.
struct StreamRequest {
  std::string device;  // --stream: an existing tty
  std::string link;    // --pty: the symlink to a pty created here
  std::string format;  // frame preset
  std::uint32_t baud_bps = 921'600;
  bool realtime = false;
  bool repeat = false;
  double reader_timeout_s = 0.0;  // 0: wait for a reader for ever

  [[nodiscard]] bool active() const { return !device.empty() || !link.empty(); }
};

struct SimulateCommand {
  SimulateRequest request;
  std::string out;  // --out: a CSV file, or a directory for a set; optional when streaming
  StreamRequest stream;
};

// Errors: no --out and no stream, a set to stream, the scenario's own (--scenario, --profile-x,
// plan file ...), a file or device that cannot be written.
[[nodiscard]] Status run_simulate(const SimulateCommand& command, CommandStreams io);

}  // namespace gyrogate::calib
