// Training and test matrices built from recordings of one gyro axis.
#pragma once

#include <cstddef>
#include <limits>
#include <span>
#include <vector>

#include <Eigen/Core>

#include "base/expected.hpp"
#include "model/input_layout.hpp"

namespace gyrogate::model::training {

// One recording of one axis. Rows [begin, end) become samples; samples before `begin` still feed
// the delay line (a test set that starts at sample 100 sees samples 99, 98, ... as its taps).
// temp_degC may be empty unless the layout uses temperature; reference_dps may be empty for a
// dataset that is only to be predicted (targets are then left empty).
struct AxisSeries {
  std::span<const double> raw_dps;
  std::span<const double> temp_degC;
  std::span<const double> reference_dps;
  std::size_t begin = 0;
  std::size_t end = std::numeric_limits<std::size_t>::max();  // clamped to raw_dps.size()
};

// inputs: N x layout.dimension(), one row per sample; targets: N reference rates [deg/s].
struct Dataset {
  Eigen::MatrixXd inputs;
  Eigen::VectorXd targets;

  [[nodiscard]] Eigen::Index size() const { return inputs.rows(); }
};

// Stacks the rows of every series. Fails (naming the series index and the problem) on mismatched
// lengths, a missing temperature or reference, a non-finite value, or an empty result.
[[nodiscard]] Expected<Dataset> make_dataset(std::span<const AxisSeries> series,
                                             const InputLayout& layout, bool need_targets = true);

}  // namespace gyrogate::model::training
