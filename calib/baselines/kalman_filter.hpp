// Scalar Kalman filter for a rate gyro at (nearly) constant rate, one of the paper's two
// filtering baselines.
//
// Model, per sample k:
//   state        x_k = x_{k-1} + w_k,  w_k ~ N(0, q)   (true rate, deg/s; random walk)
//   measurement  z_k = x_k + v_k,      v_k ~ N(0, r)   (raw gyro rate, deg/s)
// q and r are variances per sample, in (deg/s)^2.
//
// Step: predict P- = P + q (x unchanged); gain K = P- / (P- + r); x += K (z - x);
// P = (1 - K) P-.
//
// The noise comes from one of two explicit sources (KalmanNoise::source):
//   kAllan    noise_from_allan(): r = N^2 fs, q = max(K^2 / fs, min_q_over_r * r), from the
//             angle-random-walk coefficient N (deg/s/sqrt(Hz)) and rate-random-walk K
//             (deg/s/sqrt(s)) of an Allan-variance fit, at sample rate fs (Hz).
//   kTrained  tune_kalman(): r = variance of (raw - reference) on a training set (mean
//             removed: a constant bias is not noise and no filter of this model removes it);
//             q minimises the MSE of the filtered raw vs the reference over that set: a grid
//             over log10(q/r) followed by a golden-section search on log q around the best
//             grid point.
//   kGiven    make_kalman_noise(): values supplied by the caller.
//
// Steady state: the Riccati recursion P-_{k+1} = P_k + q, P_k = P-_k r / (P-_k + r) has the
// fixed point P- = (q + sqrt(q^2 + 4 q r)) / 2, gain K = P- / (P- + r), P = K r.
//
// Thread-safety: all functions are re-entrant; a ScalarKalmanFilter object is not thread-safe
// (one thread updates it).
#pragma once

#include <cstddef>
#include <span>
#include <string_view>
#include <vector>

#include "base/expected.hpp"

namespace gyrogate::calib {

enum class KalmanNoiseSource { kGiven, kAllan, kTrained };
[[nodiscard]] std::string_view to_string(KalmanNoiseSource source);

struct KalmanNoise {
  double q_dps2 = 0.0;  // process (rate random walk) variance per sample, >= 0
  double r_dps2 = 0.0;  // measurement (white rate noise) variance per sample, > 0
  KalmanNoiseSource source = KalmanNoiseSource::kGiven;
};

// Checks q >= 0 and r > 0, both finite. Errors name "q_dps2" or "r_dps2".
[[nodiscard]] Status validate(const KalmanNoise& noise);
[[nodiscard]] Expected<KalmanNoise> make_kalman_noise(double q_dps2, double r_dps2);

inline constexpr double kDefaultMinQOverR = 1e-12;

// r = N^2 * fs, q = max(K^2 / fs, min_q_over_r * r) (the floor keeps q > 0 when the fit found no
// rate random walk). Units: N in deg/s/sqrt(Hz) (= deg/sqrt(s)), K in deg/s/sqrt(s), fs in Hz.
// Errors name the argument: N must be finite and > 0 ("angle_random_walk_dps_per_sqrt_hz"), K
// finite and >= 0 ("rate_random_walk_dps_per_sqrt_s"), fs finite and > 0 ("sample_rate_hz"),
// min_q_over_r finite and > 0 ("min_q_over_r").
[[nodiscard]] Expected<KalmanNoise> noise_from_allan(double angle_random_walk_dps_per_sqrt_hz,
                                                     double rate_random_walk_dps_per_sqrt_s,
                                                     double sample_rate_hz,
                                                     double min_q_over_r = kDefaultMinQOverR);

struct KalmanSteadyState {
  double p_prior_dps2 = 0.0;  // P-: predicted error variance
  double p_post_dps2 = 0.0;   // P = K r: filtered error variance when the rate does follow the
                              // random walk of variance q
  double gain = 0.0;          // K
  // Error variance of the steady-state filter (an exponential smoother of gain K) when the true
  // rate is exactly constant: K r / (2 - K). This is what a constant-rate recording measures.
  double constant_rate_error_variance_dps2 = 0.0;
};

// Closed-form steady state. q = 0 gives P- = 0 and K = 0 (the limit of averaging forever).
[[nodiscard]] Expected<KalmanSteadyState> kalman_steady_state(const KalmanNoise& noise);

class ScalarKalmanFilter {
 public:
  // Starts without a state: the first finite measurement sets x = z, P = r (gain 1, the limit
  // of an uninformative prior).
  [[nodiscard]] static Expected<ScalarKalmanFilter> create(const KalmanNoise& noise);
  // Starts from a prior x0 (deg/s, finite) with variance p0 ((deg/s)^2, finite, >= 0).
  // Errors name "x0_dps" or "p0_dps2", or the noise's field.
  [[nodiscard]] static Expected<ScalarKalmanFilter> create(const KalmanNoise& noise, double x0_dps,
                                                           double p0_dps2);

  // One predict + update step with measurement z (deg/s); returns the filtered rate.
  // A non-finite z is a missing measurement: the step predicts only (P grows by q, x stays, the
  // gain reported is 0). Before the first finite measurement of an uninitialised filter it
  // returns NaN.
  double update(double z_dps);

  [[nodiscard]] double rate_dps() const { return x_; }
  [[nodiscard]] double variance_dps2() const { return p_; }  // posterior P
  [[nodiscard]] double last_gain() const { return gain_; }
  [[nodiscard]] bool initialised() const { return initialised_; }
  [[nodiscard]] const KalmanNoise& noise() const { return noise_; }

 private:
  ScalarKalmanFilter(const KalmanNoise& noise, bool initialised, double x0, double p0)
      : noise_(noise), initialised_(initialised), x_(x0), p_(p0) {}

  KalmanNoise noise_;
  bool initialised_ = false;
  double x_ = 0.0;
  double p_ = 0.0;
  double gain_ = 0.0;
};

// Filters a whole series with a fresh uninitialised filter (output[0] = z[0]).
// Errors: empty input ("z"), a non-finite sample ("z[i]"), bad noise.
[[nodiscard]] Expected<std::vector<double>> kalman_filter_series(std::span<const double> z_dps,
                                                                 const KalmanNoise& noise);

struct KalmanTuningOptions {
  // The search range of log10(q / r) and its coarse grid step.
  double log10_q_over_r_min = -12.0;
  double log10_q_over_r_max = 2.0;
  double grid_step_log10 = 0.5;
  // Golden-section stop: bracket width in log10(q) units.
  double tolerance_log10 = 1e-4;
  int max_golden_iterations = 200;
  // Where independent recordings start inside the concatenated series (0 need not be listed):
  // the filter restarts at each, and r is the pooled variance of raw - reference about each
  // recording's own mean. Empty: one recording.
  std::vector<std::size_t> segment_starts;
};

struct KalmanTuning {
  KalmanNoise noise;               // source = kTrained
  double training_mse_dps2 = 0.0;  // of the filtered raw vs the reference, each recording's
                                   // mean error removed (the score q was chosen by)
  double raw_mse_dps2 = 0.0;       // of the raw vs the reference (bias included)
  double residual_mean_dps = 0.0;  // mean of raw - reference (not removed by the filter)
  int evaluations = 0;             // filter runs spent
  bool at_lower_bound = false;     // best q is at log10_q_over_r_min (e.g. a constant rate:
                                   // smaller q only averages longer)
};

// Tunes q (and measures r) on a training set: raw gyro rates and reference (turntable) rates,
// same length >= 3, deg/s. Errors: length mismatch or too short ("reference", "raw"), a
// non-finite sample ("raw[i]", "reference[i]"), zero residual variance ("raw"), bad options
// ("options.<field>").
[[nodiscard]] Expected<KalmanTuning> tune_kalman(std::span<const double> raw_dps,
                                                 std::span<const double> reference_dps,
                                                 const KalmanTuningOptions& options = {});

}  // namespace gyrogate::calib
