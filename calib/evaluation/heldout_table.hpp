// The held-out table (issue 15, point 6): every method over every held-out recording, per axis,
// with its MSE against the turntable, the floor's MSE (calib/evaluation/floor_metrics.hpp) and
// their ratio, and on a sine recording its lag at the sine's frequency
// (calib/evaluation/sine_delay.hpp). The methods are given as functions from a recording to their
// outputs, so that any model (ours, the paper's ELM, a filter) enters the same way and is scored
// the same way.
//
// Pure apart from what the methods do.
#pragma once

#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "base/expected.hpp"
#include "protocol/recording_csv.hpp"

namespace gyrogate::calib {

struct HeldOutRecording {
  std::string name;
  protocol::Recording recording;  // with reference and floor columns
  std::optional<double> sine_hz;  // the frequency of its sines: its lag is measured there
};

// The sine frequency of the held-out scenarios that are sines (heldout-sine-1hz: 1,
// heldout-sine-10hz: 10); nullopt for the others.
[[nodiscard]] std::optional<double> held_out_sine_hz(std::string_view name);

struct HeldOutMethod {
  std::string name;
  // One output vector per axis of the recording (recording.axis_count()), each as long as it.
  std::function<Expected<std::vector<std::vector<double>>>(const protocol::Recording&)> run;
};

struct HeldOutRow {
  std::string recording;
  std::size_t axis = 0;  // 0 x, 1 y, 2 z
  std::string method;
  double mse_dps2 = 0.0;
  double floor_mse_dps2 = 0.0;
  double mse_over_floor = 0.0;
  std::optional<double> lag_samples;  // sine recordings only
  // The mean error (output - reference) over the last tenth of the recording minus that over
  // its first tenth, deg/s: on the thermal ramp at rest, how far the bias drifts with the
  // temperature.
  double mean_error_drift_dps = 0.0;
};

// Rows in the order recording, axis, method. Errors name the recording and the method.
[[nodiscard]] Expected<std::vector<HeldOutRow>> held_out_table(
    const std::vector<HeldOutRecording>& recordings, const std::vector<HeldOutMethod>& methods);

// Markdown: per recording one table, a row per method, per axis "MSE / floor" and, on sine
// recordings, the lag in sample periods; on the thermal ramp the mean error's drift.
[[nodiscard]] std::string held_out_markdown(const std::vector<HeldOutRow>& rows);

// Markdown: one table, a row per recording, per axis the MSE of `numerator` over that of
// `denominator` (two methods of the rows), e.g. ours over its causal floor.
[[nodiscard]] std::string held_out_ratio_markdown(const std::vector<HeldOutRow>& rows,
                                                  const std::string& numerator,
                                                  const std::string& denominator);

// The raw gyro as a method (its outputs are its raw columns).
[[nodiscard]] HeldOutMethod raw_method();

}  // namespace gyrogate::calib
