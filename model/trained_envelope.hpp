// The trained envelope: the ranges of a gyro model's inputs seen in training (each raw rate
// axis, the temperature, and where training had them the temperature's rate of change and the
// three accelerations), and the rule that says whether a new sample lies inside them.
//
// Margin rule: a quantity seen in [lo, hi] accepts values in [lo - m, hi + m] with
//   m = max(margin_fraction * (hi - lo), floor)
// where floor is min_rate_margin_dps for rates, min_temp_margin_degC for the temperature,
// min_temp_rate_margin_degC_per_min for its rate and min_acc_margin_g for accelerations.
// The fraction allows the small extrapolation a smooth fit handles; the floor keeps a range
// that training saw as (nearly) one value from rejecting the sensor's own noise around it.
// Defaults: 5 %, 0.5 deg/s, 2 degC. The limits are inclusive; NaN is never inside.
// When has_temperature is false (training had no temperature), the temperature is not checked;
// the same for has_temp_rate and has_acceleration (a sample without accelerations is not checked
// on them: model/gyro_model.hpp skips the residuals that need them).
// contains() is pure, allocation-free and never throws.
#pragma once

#include <array>
#include <span>

#include "base/axes.hpp"
#include "base/expected.hpp"
#include "model/sensor_context.hpp"

namespace gyrogate::model {

struct SeenRange {
  double lo = 0.0;
  double hi = 0.0;
  friend bool operator==(const SeenRange&, const SeenRange&) = default;
};

struct TrainedEnvelope {
  static constexpr int kMaxAxes = static_cast<int>(gyrogate::kMaxAxes);  // base/axes.hpp, as an int

  int axes = 1;                                    // rate axes recorded, in [1, 3]
  std::array<SeenRange, kMaxAxes> rate_range_dps;  // raw rates seen [deg/s]; entries >= axes unused
  bool has_temperature = false;
  SeenRange temp_range_degC;
  double margin_fraction = 0.05;      // >= 0
  double min_rate_margin_dps = 0.5;   // >= 0
  double min_temp_margin_degC = 2.0;  // >= 0
  // The temperature's rate of change [degC/min] and the accelerations [g]: recorded when a
  // residual may take them (training saw them); files before them have neither.
  bool has_temp_rate = false;
  SeenRange temp_rate_range_degC_per_min;
  bool has_acceleration = false;
  std::array<SeenRange, 3> acc_range_g;
  double min_temp_rate_margin_degC_per_min = 1.0;  // >= 0
  double min_acc_margin_g = 0.1;                   // >= 0

  // start() sets the ranges to one training sample, extend() widens them by one more;
  // raw_dps[0..axes) [deg/s].
  void start(std::span<const double, kMaxAxes> raw_dps, double temp_degC) noexcept;
  void extend(std::span<const double, kMaxAxes> raw_dps, double temp_degC) noexcept;
  // The same with the context's temperature, its rate (when has_temp_rate) and accelerations
  // (when has_acceleration; the context must have them then).
  void start(std::span<const double, kMaxAxes> raw_dps, const SensorContext& context) noexcept;
  void extend(std::span<const double, kMaxAxes> raw_dps, const SensorContext& context) noexcept;

  // Whether raw_dps[0..axes) and temp_degC lie inside the ranges widened by the margin rule.
  [[nodiscard]] bool contains(std::span<const double, kMaxAxes> raw_dps,
                              double temp_degC) const noexcept;
  // The same, and the temperature rate (when has_temp_rate) and the accelerations (when
  // has_acceleration and the context has them).
  [[nodiscard]] bool contains(std::span<const double, kMaxAxes> raw_dps,
                              const SensorContext& context) const noexcept;

  // axes in range, values finite, lo <= hi, margins >= 0. Errors name the field.
  [[nodiscard]] Status validate() const;

  friend bool operator==(const TrainedEnvelope&, const TrainedEnvelope&) = default;
};

}  // namespace gyrogate::model
