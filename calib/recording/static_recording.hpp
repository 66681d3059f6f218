// A static recording as `gyrocal allan` and `gyrocal bias` take it: read through the reading
// options (calib/recording/gyro_csv_import.hpp), its timing checked (gaps refused or the longest
// gap-free part kept), each axis checked for motion (refused unless allowed). File I/O: reads the
// file.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "base/expected.hpp"
#include "calib/recording/gyro_csv_import.hpp"
#include "calib/recording/recording_checks.hpp"

namespace gyrogate::calib {

// The options every subcommand that reads recordings takes (gyrocal's shared reading options).
struct ReadingOptions {
  std::string columns;              // --columns, empty: the project's header
  std::string rate_unit = "deg/s";  // --rate-unit
  std::string time_unit = "s";      // --time-unit
  std::optional<double> from_s, to_s;
  std::optional<double> rate_hz;  // --rate-hz: instead of the median step
  std::string gaps = "refuse";    // --gaps: refuse | split (keep the longest gap-free part)
  bool allow_motion = false;      // --allow-motion
};

// Reads and imports `path` (errors name the file).
[[nodiscard]] Expected<ImportedRecording> read_gyro_recording(const std::string& path,
                                                              const ReadingOptions& options);

struct StaticRecording {
  ImportedRecording recording;      // cut to the part analysed
  SampleTiming timing;              // of the whole file as read
  std::vector<std::string> notes;   // what was done: the part kept, motion allowed, ...
  std::vector<MotionCheck> motion;  // per axis present, in x, y, z order
};

// read_gyro_recording, then the checks. Errors: a gap with --gaps refuse ("FILE: gap at
// t = 5.01 s (line 503): step 5 s > 1.5 x the median step 0.01 s; ..."), an unknown --gaps, an
// axis that moves without --allow-motion ("FILE: axis x is not static: trend: ...").
[[nodiscard]] Expected<StaticRecording> read_static_recording(const std::string& path,
                                                              const ReadingOptions& options);

}  // namespace gyrogate::calib
