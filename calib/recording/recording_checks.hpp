// The checks a recording passes before an Allan or bias analysis: its sample timing (rate from
// the median step, jitter, gaps) and whether the gyro stood still. Pure, any thread.
#pragma once

#include <optional>
#include <span>
#include <string>
#include <vector>

#include "base/expected.hpp"
#include "calib/recording/gyro_csv_import.hpp"

namespace gyrogate::calib {

// A break in the sample sequence before row `row` (0-based in the recording as imported).
struct SampleGap {
  std::size_t row = 0;
  double time_s = 0.0;  // time of the row after the gap, from the first sample
  double step_s = 0.0;  // the time step across it
  std::string rule;     // "step 0.25 s > 1.5 x the median step 0.01 s" or "counter 17 -> 40"
};

struct SampleTiming {
  double sample_rate_hz = 0.0;  // 1 / median step, or the rate given
  bool rate_given = false;      // from --rate-hz
  double median_step_s = 0.0;
  double jitter_rms_s = 0.0;  // RMS of (step - median step) over the steps that are no gap
  double jitter_max_s = 0.0;  // largest |step - median step| among them
  std::vector<SampleGap> gaps;
};

// Gaps: a step over 1.5 times the median step, or a frame counter that does not advance by 1
// (a counter back to 0 is a wrap, not a gap). rate_hz: the rate to use instead of the median
// step's (finite and > 0, else an error naming --rate-hz).
[[nodiscard]] Expected<SampleTiming> check_timing(const ImportedRecording& r,
                                                  std::optional<double> rate_hz);

// [begin, end) of the longest run of rows without a gap.
struct RowRange {
  std::size_t begin = 0, end = 0;
};
[[nodiscard]] RowRange longest_gap_free_range(const SampleTiming& t, std::size_t rows);

// Whether the gyro stood still, from the rate of one axis cut into 10 equal segments:
//  - trend: the least-squares line over the whole series changes by more than 3 times the
//    median segment standard deviation from start to end;
//  - variance: the largest segment variance is over 9 times the smallest, or the segment means
//    span more than 5 times the median segment standard deviation (a step in the rate).
// A static gyro's bias drift and noise stay far below these (a MEMS gyro's bias instability is
// a fraction of its sample noise); a turntable step, ramp or a warming drift does not.
// Series under 20 samples are not judged (moving = false, reason says so).
struct MotionCheck {
  bool moving = false;
  double trend_change_dps = 0.0;  // the line's change over the series
  double noise_dps = 0.0;         // the median segment standard deviation
  double variance_ratio = 0.0;    // largest / smallest segment variance
  double mean_span_dps = 0.0;     // largest - smallest segment mean
  std::string reason;             // why moving (empty if not)
};
[[nodiscard]] MotionCheck check_static(std::span<const double> rate_dps);

}  // namespace gyrogate::calib
