#include "calib/cli/plateaus_command.hpp"

#include <array>
#include <cstdio>
#include <span>
#include <string>
#include <vector>

#include "base/axes.hpp"
#include "base/number_text.hpp"
#include "calib/recording/plateau_detection.hpp"
#include "calib/recording/recording_checks.hpp"

namespace gyrogate::calib {
Status run_plateaus(const PlateausCommand& command, CommandStreams io) {
  const std::string& recording = command.recording;
  const ReadingOptions& reading = command.reading;
  const double settle_s = command.settle_s;
  const double min_duration_s = command.min_duration_s;
  auto read = read_gyro_recording(recording, reading);
  if (!read) return read.error();
  const ImportedRecording& r = read.value();
  auto timing = check_timing(r, reading.rate_hz);
  if (!timing) return timing.error();
  std::array<std::span<const double>, 3> rates;
  for (std::size_t a = 0; a < 3; ++a) {
    if (r.has_axis[a]) rates[a] = r.rate_dps[a];
  }
  PlateauOptions options;
  options.min_duration_s = min_duration_s;
  const std::vector<Plateau> found =
      detect_plateaus(r.time_s, rates, timing.value().sample_rate_hz, options);
  for (const Plateau& p : found) {
    std::string means;
    for (std::size_t a = 0; a < 3; ++a) {
      if (!p.mean_dps[a]) continue;
      char text[64];
      std::snprintf(text, sizeof text, " %s %.4f", std::string(axis_name(a)).c_str(),
                    *p.mean_dps[a]);
      means += text;
    }
    std::fprintf(io.err, "gyrocal: plateau %.3f .. %.3f s:%s deg/s (raw)\n", p.start_s, p.end_s,
                 means.c_str());
  }
  if (found.empty())
    return Error{recording,
                 "has no plateau of " + format_number("%g", min_duration_s) + " s or longer"};
  std::fputs(plateaus_as_plan(found, settle_s, recording).c_str(), io.out);
  return Done{};
}

}  // namespace gyrogate::calib
