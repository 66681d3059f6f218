// How a lead filter (model/lead_filter.hpp) behind a sensor's own low-pass
// (model/sensor_dynamics.hpp) responds, the way a control engineer reads a sensor chain: the
// magnitude over frequency (Bode) and the response to an instantaneous rate step, of the raw
// sensor S and of the compensated chain C = F S (F the lead filter of one axis).
//
// The contracts the design (model/training/lead_filter_fit) holds C to, on the identified sensor:
//  - gain: 20 log10 |C(f)| <= max_gain_db at every frequency up to Nyquist;
//  - error: |C(f) - 1| <= max_error_over_raw |S(f) - 1| at every frequency;
//  - step: overshoot at most the raw's + overshoot_margin_points, 2 % settling at most the raw's +
//    settling_margin_s;
//  - noise: sum_k F_k^2 <= the noise bound (checked by the fit).
// Times are in ms from the step (at sample 0), at the sensor's sample rate.
#pragma once

#include <array>
#include <span>
#include <vector>

#include "model/sensor_dynamics.hpp"

namespace gyrogate::model::training {

struct ResponseContracts {
  double max_gain_db = 0.5;              // > 0
  double overshoot_margin_points = 2.0;  // percentage points over the raw's overshoot, >= 0
  double settling_margin_s = 0.001;      // over the raw's 2 % settling, >= 0
  // |C(f) - 1| <= max_error_over_raw |S(f) - 1| at every frequency, >= 1: a sine of any frequency
  // followed at least as closely as by the raw gyro when 1 (the default, which leaves the lead
  // filter the identity: see model/training/lead_filter_fit.hpp); 1.05 lets the error at some
  // frequency grow by 5 % (10 % in MSE) to buy lag.
  double max_error_over_raw = 1.0;
};

struct StepMetrics {
  double overshoot_percent = 0.0;  // 100 (max - 1), 0 when never above 1
  double rise_10_90_ms = 0.0;      // from 10 % to 90 % of the step (interpolated)
  double delay_ms = 0.0;           // to 50 % of the step (interpolated)
  double settling_ms = 0.0;        // from which on it stays within 2 % of the step
};

struct MagnitudeAt {
  double frequency_hz = 0.0;
  double raw_db = 0.0;          // 20 log10 |S|
  double compensated_db = 0.0;  // 20 log10 |C|
};

struct LeadResponse {
  StepMetrics raw, compensated;
  std::array<MagnitudeAt, 3> vibration{};  // at 60, 120 and 200 Hz (those below Nyquist; else 0)
  double flat_bandwidth_hz = 0.0;          // |C| within +-max_gain_db from DC up to this frequency
  double max_gain_db = 0.0;                // the largest 20 log10 |C| up to Nyquist
  double max_gain_at_hz = 0.0;
  double max_error_ratio = 0.0;  // the largest |C - 1| / |S - 1| over (0, Nyquist)
  double raw_group_delay_ms = 0.0, compensated_group_delay_ms = 0.0;      // at DC
  double raw_lag_10hz_samples = 0.0, compensated_lag_10hz_samples = 0.0;  // phase lag at 10 Hz
  bool meets_contracts = false;  // gain, error (within 1e-3) and step as ResponseContracts say
};

// sensor: order > 0 (with order 0 the raw response is flat and instantaneous); coefficients: the
// lead filter's taps of one axis (coefficients[k] weighs the rate k samples ago; {1} is the
// identity).
[[nodiscard]] LeadResponse lead_response(const SensorDynamics& sensor,
                                         std::span<const double> coefficients,
                                         const ResponseContracts& contracts = {});

// The step response's metrics of a sampled step response (s[n] at n / sample_rate_hz).
[[nodiscard]] StepMetrics step_metrics(std::span<const double> step, double sample_rate_hz);

// The compensated chain's step response (F * S's), `samples` long.
[[nodiscard]] std::vector<double> compensated_step(const SensorDynamics& sensor,
                                                   std::span<const double> coefficients,
                                                   int samples);

struct BodePoint {
  double frequency_hz = 0.0;
  double sensor_db = 0.0, lead_db = 0.0, compensated_db = 0.0;
};
// `points` frequencies log-spaced from sample_rate / 2000 to Nyquist.
[[nodiscard]] std::vector<BodePoint> bode(const SensorDynamics& sensor,
                                          std::span<const double> coefficients, int points);

}  // namespace gyrogate::model::training
