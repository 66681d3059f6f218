// A turntable plan: the segments of one long record-mode run, each with its time range and its
// rate per axis, and the settling time cut after each change. A TOML file:
//
//   settle_s = 2.0            # optional, default 0: cut from the start of every segment
//   [[segment]]
//   start_s = 0.0             # seconds from the recording's first sample
//   end_s = 60.0
//   x_dps = -20.0             # the turntable's rate seen by each axis of the recording
//   y_dps = 0.0
//   z_dps = 0.0               # needed when the recording has z
//
// Segments must not overlap and must ascend. Pure (the caller reads the file).
#pragma once

#include <array>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "base/expected.hpp"
#include "protocol/recording_csv.hpp"

namespace gyrogate::calib {

struct PlanSegment {
  double start_s = 0.0, end_s = 0.0;
  std::array<std::optional<double>, 3> rate_dps;
};

struct TurntablePlan {
  double settle_s = 0.0;
  std::vector<PlanSegment> segments;
};

// Errors: "plan.toml:LINE:COLUMN: ..." for TOML syntax; "plan.toml: segment[2].end_s: ..." for a
// missing or bad key (start/end finite, end > start + settle, ascending without overlap; rates
// finite; unknown keys refused).
[[nodiscard]] Expected<TurntablePlan> parse_turntable_plan(std::string_view text,
                                                           std::string_view source);

// One recording per segment: the rows with start + settle <= t - t0 <= end (the accelerometer
// columns too when the recording has them), the reference columns
// filled with the segment's rates. Errors: the recording has reference columns already, an axis of
// the recording without a rate in a segment, a segment that keeps fewer than 2 rows (named with
// its index and time range).
struct PlannedRun {
  std::string name;  // "seg1_x-20_y0"
  double start_s = 0.0, end_s = 0.0;
  protocol::Recording recording;
};
[[nodiscard]] Expected<std::vector<PlannedRun>> apply_turntable_plan(const protocol::Recording& r,
                                                                     const TurntablePlan& plan,
                                                                     std::string_view source);

}  // namespace gyrogate::calib
