// Fitting the lead filter (model/lead_filter.hpp) of a gyro model, per axis, in two steps:
//
//  1. Identify the sensor's own low-pass S (model/training/sensor_identification.hpp) from the raw
//     rates and `desired` (what the sensor would have given without its lag: the linear stage's
//     inverse of the turntable reference, see model/training/gyro_training). No lag found: that
//     axis keeps the identity.
//  2. Design the FIR filter F (taps coefficients, summing to 1) as a constrained fit to the run:
//     minimise the run's MSE of F * raw against desired (relative to the identity's) plus
//     lag_weight (lag / raw lag)^2, the lag being the compensated chain's group delay at DC,
//     subject to the contracts of model/training/lead_response.hpp on the compensated chain C = F
//     S:
//       - gain      |C(f)| <= max_gain_db at every frequency up to Nyquist (a grid of
//                   frequency_grid points): no vibration above the run's band is amplified;
//       - error     |C(f) - 1| <= max_error_over_raw |S(f) - 1| at every frequency of the grid: a
//                   sine of any frequency (vibration) followed about as closely as by raw;
//       - step      overshoot at most the raw's + overshoot_margin_points, 2 % settling at most the
//                   raw's + settling_margin_s: no ringing on a shock;
//       - noise     sum_k F_k^2 <= max_noise_gain (white noise no louder than the sensor's).
//     All are convex in F (disks, half-planes and one ellipsoid), so the fit is one convex problem,
//     solved by the barrier method (model/training/barrier_solver.hpp). The run's chirps fix the
//     in-band trade between lag and magnitude; the contracts fix what the run cannot see. The lag
//     term: a calibration run's chirps weigh the in-band magnitude flatness far more than the lag a
//     servo loop's phase margin pays for; without it the fit keeps most of the sensor's lag.
//     Under a +0.5 dB gain bound a causal filter buys its lead with a rising magnitude (Bode's
//     gain-phase relation), so the lag left is what the bound allows, not zero.
//     The default max_error_over_raw = 1 (never farther from the truth than raw, at any
//     frequency) leaves the identity: under the white-noise bound a causal filter that removes lag
//     at low frequencies is farther from the truth than raw somewhere between 60 and 400 Hz, and as
//     the error bound tends to 1 the design tends to the identity (docs/model.md has the sweep).
//     The design is then skipped and `why` says so; a bound above 1 (gyrocal train
//     --lead-max-error-over-raw) buys lag with that much more error at the worst frequency.
// An axis keeps its filter only when the filter lowers the MSE of a blocked cross-validation
// (validation_blocks folds of contiguous rows, each predicted by the filter designed on the others)
// by at least min_gain, and the designed filter meets every contract on the identified sensor
// (checked on a dense grid by lead_response()); otherwise that axis is the identity, and `why`
// says which. No axis kept: the identity filter. The filter records the identified sensor.
// Delay lines: rows before a series' `begin` feed its taps; before row 0 the taps repeat row 0,
// as GyroCompensator does at the start of a stream.
#pragma once

#include <array>
#include <cstddef>
#include <span>
#include <string>

#include "base/expected.hpp"
#include "model/lead_filter.hpp"
#include "model/sensor_dynamics.hpp"
#include "model/training/lead_response.hpp"

namespace gyrogate::model::training {

struct LeadFitSeries {
  // Axes [0, n): raw rates and the desired filter outputs [deg/s], of one length.
  std::array<std::span<const double>, LeadFilter::kMaxAxes> raw_dps;
  std::array<std::span<const double>, LeadFilter::kMaxAxes> desired_dps;
  std::size_t begin = 0, end = 0;  // the rows fitted, end <= the length
};

struct LeadFitOptions {
  int axes = 3;                    // in [1, 3]
  int taps = 32;                   // in [2, 32]
  int validation_blocks = 5;       // in [2, 100]
  double min_gain = 0.02;          // in [0, 1)
  double sample_rate_hz = 2000.0;  // of the series, > 0
  // Bound on sum_k coefficients[k]^2, >= 1: 1 keeps the white noise's variance at most the
  // sensor's (a gyro without static errors is then never made noisier at rest), 1.1 would let
  // it grow by 10 %.
  double max_noise_gain = 1.0;
  ResponseContracts contracts;
  double lag_weight = 0.5;   // >= 0: weight of (lag / raw lag)^2 beside the relative MSE
  int frequency_grid = 256;  // frequencies of the gain and error constraints, in [16, 4096]
};

struct LeadFitResult {
  LeadFilter filter;  // its `sensor` the identified dynamics of each axis
  // Per axis, MSE [(deg/s)^2] of the blocked validation without a filter (raw against desired)
  // and with the designed one, and whether the axis kept it.
  std::array<double, LeadFilter::kMaxAxes> blocked_mse_identity_dps2{};
  std::array<double, LeadFilter::kMaxAxes> blocked_mse_filter_dps2{};
  std::array<bool, LeadFilter::kMaxAxes> kept{};
  std::array<double, LeadFilter::kMaxAxes> noise_gain{};  // sum_k coefficients[k]^2 of each axis
  // The identified sensor's response with the kept filter (the identity's when not kept).
  std::array<LeadResponse, LeadFilter::kMaxAxes> response{};
  std::array<std::string, LeadFilter::kMaxAxes> why{};  // why an axis keeps the identity
};

// The fewest fitted rows fit_lead_filter() takes: 4 per free coefficient in each validation fold.
[[nodiscard]] std::size_t lead_fit_min_rows(const LeadFitOptions& options);

// Errors name the option, the series ("series 2: ...", or "series" with fewer than
// lead_fit_min_rows() rows in all) or the axis whose design failed.
[[nodiscard]] Expected<LeadFitResult> fit_lead_filter(std::span<const LeadFitSeries> series,
                                                      const LeadFitOptions& options);

// Step 2 alone, for a sensor known per axis (axes whose sensor is none keep the identity), on
// every row, without the validation: the best causal filter of `taps` taps under the contracts for
// these series (the held-out "causal floor" fits it on the recording it then scores).
[[nodiscard]] Expected<LeadFilter> design_lead_filter(
    std::span<const LeadFitSeries> series,
    const std::array<SensorDynamics, LeadFilter::kMaxAxes>& sensor, const LeadFitOptions& options);

}  // namespace gyrogate::model::training
