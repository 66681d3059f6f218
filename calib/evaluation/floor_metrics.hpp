// A method's error against the floor that no memoryless calibration can beat: per recording and
// axis, the floor's MSE (the mean square of the simulator's floor column: its noise terms,
// calib/sim/gyro_error_model.hpp) and a method's MSE against the reference, and their ratio. A
// ratio of 1 is the best a memoryless calibration can do; a model with memory (delay taps, filters)
// may go below 1 by smoothing the noise. Pure; any thread.
#pragma once

#include <cstddef>
#include <optional>
#include <span>
#include <vector>

#include "base/expected.hpp"
#include "protocol/recording_csv.hpp"

namespace gyrogate::calib {

struct FloorComparison {
  std::size_t samples = 0;      // samples compared
  double floor_mse_dps2 = 0.0;  // mean of floor^2, (deg/s)^2
  double mse_dps2 = 0.0;        // mean of (output - reference)^2, (deg/s)^2
  double mse_over_floor = 0.0;  // mse_dps2 / floor_mse_dps2
};

// Over the samples k with selected[k] (every sample when `selected` is empty): floor_dps,
// reference_dps and output_dps of one axis, of equal lengths (and selected's, when given).
// Errors: lengths differ ("output_dps"/"selected"), no sample selected ("selected"), the floor's
// MSE is 0 ("floor_dps": a noiseless gyro has no floor to compare with).
[[nodiscard]] Expected<FloorComparison> compare_to_floor(std::span<const double> floor_dps,
                                                         std::span<const double> reference_dps,
                                                         std::span<const double> output_dps,
                                                         std::span<const bool> selected = {});

// The mean square of floor_dps over its rows [begin, end) ((deg/s)^2); nullopt when the range
// is empty or out of bounds.
[[nodiscard]] std::optional<double> floor_mse_dps2(std::span<const double> floor_dps,
                                                   std::size_t begin, std::size_t end);

// The same per axis of `recording` (x, y, then z when it has z) for a method's outputs, one
// vector per axis (outputs.size() == recording.axis_count()). Error when the recording has no
// floor or reference columns ("recording"), or as above with the axis named ("z.output_dps").
[[nodiscard]] Expected<std::vector<FloorComparison>> compare_recording_to_floor(
    const protocol::Recording& recording, std::span<const std::vector<double>> outputs);

}  // namespace gyrogate::calib
