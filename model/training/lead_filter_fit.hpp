// Fitting the lead filter (model/lead_filter.hpp) of a gyro model: per axis, the FIR filter on the
// raw rate whose output comes nearest, in least squares, to what the sensor would have given
// without its lag (`desired`: the linear stage's inverse of the turntable reference, see
// model/training/gyro_training).
//
// With the coefficients' sum fixed at 1 the fit is unconstrained in g_k = coefficients[k],
// k in [1, taps):
//
//   desired[n] - raw[n] = sum_k g_k (raw[n - k] - raw[n]),      coefficients[0] = 1 - sum_k g_k
//
// Its objective is the filter's own output error, white noise included, so the plain solution is
// the run's Wiener trade between the lag removed and the noise amplified. That trade is the
// run's: a calibration run full of large fast chirps buys a strong lead that doubles the white
// noise at rest. So the fit bounds the filter's white-noise gain, sum_k coefficients[k]^2 (the
// output's variance over the input's for white input noise), at max_noise_gain: it minimises
//
//   SSE / rows + mu (sum_k coefficients[k]^2)
//
// with the smallest mu >= 0 (bisection on a log scale) whose solution meets the bound.
// An axis keeps its filter only when the filter lowers the MSE of a blocked cross-validation
// (validation_blocks folds of contiguous rows, each predicted by the filter fitted on the others)
// by at least min_gain; otherwise that axis is the identity. No axis kept: the identity filter.
// Delay lines: rows before a series' `begin` feed its taps; before row 0 the taps repeat row 0,
// as GyroCompensator does at the start of a stream.
#pragma once

#include <array>
#include <cstddef>
#include <span>

#include "base/expected.hpp"
#include "model/lead_filter.hpp"

namespace gyrogate::model {

struct LeadFitSeries {
  // Axes [0, n): raw rates and the desired filter outputs [deg/s], of one length.
  std::array<std::span<const double>, LeadFilter::kMaxAxes> raw_dps;
  std::array<std::span<const double>, LeadFilter::kMaxAxes> desired_dps;
  std::size_t begin = 0, end = 0;  // the rows fitted, end <= the length
};

struct LeadFitOptions {
  int axes = 3;               // in [1, 3]
  int taps = 32;              // in [2, 32]
  int validation_blocks = 5;  // in [2, 100]
  double min_gain = 0.02;     // in [0, 1)
  // Bound on sum_k coefficients[k]^2, >= 1: 1 keeps the white noise's variance at most the
  // sensor's (a gyro without static errors is then never made noisier at rest), 1.1 would let
  // it grow by 10 %.
  double max_noise_gain = 1.0;
};

struct LeadFitResult {
  LeadFilter filter;
  // Per axis, MSE [(deg/s)^2] of the blocked validation without a filter (raw against desired)
  // and with the fitted one, and whether the axis kept it.
  std::array<double, LeadFilter::kMaxAxes> blocked_mse_identity_dps2{};
  std::array<double, LeadFilter::kMaxAxes> blocked_mse_filter_dps2{};
  std::array<bool, LeadFilter::kMaxAxes> kept{};
  std::array<double, LeadFilter::kMaxAxes> noise_gain{};  // sum_k coefficients[k]^2 of each axis
};

// The fewest fitted rows fit_lead_filter() takes: 4 per free coefficient in each validation fold.
[[nodiscard]] std::size_t lead_fit_min_rows(const LeadFitOptions& options);

// Errors name the option, the series ("series 2: ...", or "series" with fewer than
// lead_fit_min_rows() rows in all) or the axis whose equations are singular.
[[nodiscard]] Expected<LeadFitResult> fit_lead_filter(std::span<const LeadFitSeries> series,
                                                      const LeadFitOptions& options);

}  // namespace gyrogate::model
