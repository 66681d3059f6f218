#include "calib/evaluation/floor_metrics.hpp"

#include "base/axes.hpp"

#include <string>

namespace gyrogate::calib {

Expected<FloorComparison> compare_to_floor(std::span<const double> floor_dps,
                                           std::span<const double> reference_dps,
                                           std::span<const double> output_dps,
                                           std::span<const bool> selected) {
  const std::size_t n = floor_dps.size();
  if (reference_dps.size() != n || output_dps.size() != n) {
    return Error{"output_dps", "floor, reference and output differ in length (" +
                                   std::to_string(n) + ", " + std::to_string(reference_dps.size()) +
                                   ", " + std::to_string(output_dps.size()) + ")"};
  }
  if (!selected.empty() && selected.size() != n) {
    return Error{"selected", "holds " + std::to_string(selected.size()) + " flags for " +
                                 std::to_string(n) + " samples"};
  }
  FloorComparison c;
  double floor_sum = 0.0, error_sum = 0.0;
  for (std::size_t k = 0; k < n; ++k) {
    if (!selected.empty() && !selected[k]) continue;
    const double error = output_dps[k] - reference_dps[k];
    floor_sum += floor_dps[k] * floor_dps[k];
    error_sum += error * error;
    ++c.samples;
  }
  if (c.samples == 0) return Error{"selected", "no sample to compare"};
  c.floor_mse_dps2 = floor_sum / static_cast<double>(c.samples);
  c.mse_dps2 = error_sum / static_cast<double>(c.samples);
  if (!(c.floor_mse_dps2 > 0.0)) {
    return Error{"floor_dps", "the floor's MSE is 0: no noise to compare with"};
  }
  c.mse_over_floor = c.mse_dps2 / c.floor_mse_dps2;
  return c;
}

std::optional<double> floor_mse_dps2(std::span<const double> floor_dps, std::size_t begin,
                                     std::size_t end) {
  if (begin >= end || end > floor_dps.size()) return std::nullopt;
  double sum = 0.0;
  for (std::size_t k = begin; k < end; ++k) sum += floor_dps[k] * floor_dps[k];
  return sum / static_cast<double>(end - begin);
}

Expected<std::vector<FloorComparison>> compare_recording_to_floor(
    const protocol::Recording& recording, std::span<const std::vector<double>> outputs) {
  if (!recording.has_floor || !recording.has_reference) {
    return Error{"recording",
                 "has no floor columns (floor_x_dps, ...): only simulated "
                 "recordings carry them"};
  }
  if (outputs.size() != recording.axis_count()) {
    return Error{"outputs", std::to_string(outputs.size()) + " axes for a recording of " +
                                std::to_string(recording.axis_count())};
  }
  std::vector<FloorComparison> out;
  for (std::size_t a = 0; a < recording.axis_count(); ++a) {
    Expected<FloorComparison> c =
        compare_to_floor(recording.floor_dps(a), recording.ref_dps(a), outputs[a]);
    if (!c.ok()) return Error{std::string(axis_name(a)) + "." + c.error().where, c.error().what};
    out.push_back(c.value());
  }
  return out;
}

}  // namespace gyrogate::calib
