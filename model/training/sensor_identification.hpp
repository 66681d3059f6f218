// Identifying a gyro's own low-pass (model/sensor_dynamics.hpp) from a turntable run: per axis,
// the order (none, 1 or 2) and cutoff whose filter, applied to what the sensor would have given
// without lag (`desired`: the linear stage's inverse of the reference, as the lead filter's fit
// uses), comes nearest to the raw rates in least squares:
//
//   SSE(order, fc) = sum_n (raw[n] - LP_{order, fc}(desired)[n])^2     over the fitted rows
//
// For each order a coarse log-spaced scan of fc over (sample_rate / 500, 0.49 sample_rate), then a
// golden-section search around the best point. The filter runs over each series from its first
// row, started in the steady state of that row (as the simulator's sensor and a powered sensor).
// An order is chosen only when it lowers the SSE of "no filter" by min_gain (relative); of the
// two orders (one free parameter each) the one of the lower SSE. Chirps up to a few tens of Hz
// determine the low-frequency delay (about 1 / (2 pi fc) for order 1, sqrt(2) / (2 pi fc) for order
// 2) well; the family (bilinear Butterworth) is what extrapolates it to the frequencies the run did
// not reach.
#pragma once

#include <array>
#include <span>

#include "base/expected.hpp"
#include "model/lead_filter.hpp"
#include "model/sensor_dynamics.hpp"
#include "model/training/lead_filter_fit.hpp"

namespace gyrogate::model::training {

struct SensorIdentification {
  std::array<SensorDynamics, LeadFilter::kMaxAxes> sensor{};  // order 0: no lag found
  // Per axis, the mean squared error [(deg/s)^2] of raw against desired without a filter and
  // with the chosen one.
  std::array<double, LeadFilter::kMaxAxes> mse_none_dps2{};
  std::array<double, LeadFilter::kMaxAxes> mse_chosen_dps2{};
};

// series as for fit_lead_filter (axes [0, axes)); sample_rate_hz > 0. Errors name the option or
// the series.
[[nodiscard]] Expected<SensorIdentification> identify_sensor(std::span<const LeadFitSeries> series,
                                                             int axes, double sample_rate_hz,
                                                             double min_gain = 0.02);

}  // namespace gyrogate::model::training
