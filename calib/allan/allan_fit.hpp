// The five IEEE Std 952-1997 noise coefficients of a gyro from its Allan deviation curve, by a
// weighted non-negative least-squares fit and by the standard's slope method, with their units.
// Every function here is pure (no shared state) and may be called from any thread.
#pragma once

#include <array>
#include <cstddef>
#include <optional>
#include <string>
#include <string_view>

#include "base/expected.hpp"
#include "calib/allan/allan_variance.hpp"

namespace gyrogate::calib {

// The terms of the paper's Table 2, in the order Q, N, B, K, R.
enum class AllanTerm {
  kQuantization = 0,  // Q: sigma = sqrt(3) Q / tau, slope -1
  kAngleRandomWalk,   // N: sigma = N / sqrt(tau), slope -1/2
  kBiasInstability,   // B: sigma = sqrt(2 ln2 / pi) B ~= 0.664 B, slope 0
  kRateRandomWalk,    // K: sigma = K sqrt(tau / 3), slope +1/2
  kRateRamp,          // R: sigma = R tau / sqrt(2), slope +1
};
inline constexpr std::size_t kAllanTermCount = 5;
inline constexpr std::array<AllanTerm, kAllanTermCount> kAllanTerms = {
    AllanTerm::kQuantization, AllanTerm::kAngleRandomWalk, AllanTerm::kBiasInstability,
    AllanTerm::kRateRandomWalk, AllanTerm::kRateRamp};

// sqrt(2 ln 2 / pi): the flat part of the Allan deviation of bias instability B is 0.664 B.
inline constexpr double kBiasInstabilityFactor = 0.6642824702679601;

// The coefficients in the units of the fit, the rate in deg/s and tau in s.
struct AllanCoefficients {
  double q_deg = 0.0;             // quantisation noise, deg
  double n_deg_per_sqrt_s = 0.0;  // angle random walk, deg/sqrt(s) (= deg/s/sqrt(Hz))
  double b_dps = 0.0;             // bias instability, deg/s
  double k_dps_per_sqrt_s = 0.0;  // rate random walk, deg/s/sqrt(s)
  double r_dps_per_s = 0.0;       // rate ramp, deg/s^2

  [[nodiscard]] double operator[](AllanTerm term) const;
  [[nodiscard]] double& operator[](AllanTerm term);
};

// sigma^2(tau) = 3Q^2/tau^2 + N^2/tau + (2 ln2/pi) B^2 + K^2 tau/3 + R^2 tau^2/2, in (deg/s)^2.
[[nodiscard]] double model_allan_variance(const AllanCoefficients& c, double tau_s);

// ---- Units ---------------------------------------------------------------------------------
// From the fit units to the units of the paper's Table 3 and of common datasheets. Table 3 prints
// Q in "deg/h", which is not a unit of angle, so no conversion reproduces it: Q is given in
// arcsec, as datasheets give it.
[[nodiscard]] constexpr double arcsec_from_deg(double q_deg) { return q_deg * 3600.0; }
// deg/sqrt(h) is the paper's deg/h^0.5.
[[nodiscard]] constexpr double deg_per_sqrt_hour_from_deg_per_sqrt_second(double n_deg_per_sqrt_s) {
  return n_deg_per_sqrt_s * 60.0;
}
[[nodiscard]] constexpr double deg_per_hour_from_deg_per_second(double b_dps) {
  return b_dps * 3600.0;
}
// deg/h/sqrt(h) is the paper's deg/h^1.5.
[[nodiscard]] constexpr double deg_per_hour_per_sqrt_hour_from_deg_per_second_per_sqrt_second(
    double k_dps_per_sqrt_s) {
  return k_dps_per_sqrt_s * 3600.0 * 60.0;
}
[[nodiscard]] constexpr double deg_per_hour_squared_from_deg_per_second_squared(
    double r_dps_per_s) {
  return r_dps_per_s * 3600.0 * 3600.0;
}

// Per term: its letter ("N"), its name ("angle random walk"), the unit of the fit
// ("deg/sqrt(s)"), the datasheet unit ("deg/sqrt(h)"), and the conversion between them.
[[nodiscard]] std::string_view term_symbol(AllanTerm term);
[[nodiscard]] std::string_view term_name(AllanTerm term);
[[nodiscard]] std::string_view fit_unit(AllanTerm term);
[[nodiscard]] std::string_view datasheet_unit(AllanTerm term);
[[nodiscard]] double to_datasheet_unit(AllanTerm term, double value_in_fit_unit);

// One line, the unit beside every figure, e.g.
//   "N  angle random walk   7.2000e-02 deg/sqrt(h)     (1.2000e-03 deg/sqrt(s))"
// (datasheet unit first, fit unit in brackets), or "N  angle random walk   not found" when
// `value_in_fit_unit` is empty.
[[nodiscard]] std::string format_coefficient(AllanTerm term,
                                             std::optional<double> value_in_fit_unit);
// Five such lines, each ending in '\n'.
[[nodiscard]] std::string format_coefficients(const AllanCoefficients& c);

// ---- (a) Weighted non-negative least squares -----------------------------------------------
struct AllanFitOptions {
  // Terms left out are held at zero (e.g. no rate ramp on a short recording).
  std::array<bool, kAllanTermCount> fit_term = {true, true, true, true, true};
  // Points with fewer independent clusters are not used (at least 2).
  std::size_t min_independent_clusters = 2;
  // Reweighting passes after the first solve (see fit_allan_coefficients); 0 for none.
  int reweighting_passes = 2;
};

struct AllanFit {
  AllanCoefficients coefficients;
  // Terms whose square came out at the bound 0 (the data do not show them), or not fitted.
  std::array<bool, kAllanTermCount> at_zero = {};
  std::size_t points_used = 0;
  // sqrt(sum_i w_i ((model_i - measured_i) / model_i)^2 / sum_i w_i): the weighted RMS relative
  // misfit of sigma^2.
  double relative_rms_misfit = 0.0;
};

// Fits the squares Q^2, N^2, B^2, K^2, R^2 (each >= 0) of model_allan_variance to the curve's
// sigma^2 by Lawson-Hanson non-negative least squares. Each point i is weighted by its number
// of independent clusters: the estimate of sigma^2 from K_i clusters has a relative standard
// deviation of about sqrt(2 / (K_i - 1)), so the residual minimised is the relative one,
// sqrt(K_i - 1) (model_i - measured_i) / s_i. On the first solve s_i is the measured sigma^2;
// each reweighting pass then uses the previous solution's model value, which reduces the pull
// of points that scatter low (dividing by a measured value favours them).
// Errors: no usable point (every point has fewer clusters than asked for or sigma^2 = 0 or not
// finite), no term to fit, min_independent_clusters < 2, reweighting_passes < 0.
[[nodiscard]] Expected<AllanFit> fit_allan_coefficients(const AllanCurve& curve,
                                                        const AllanFitOptions& options = {});

// ---- (b) The slope method of IEEE Std 952 --------------------------------------------------
struct SlopeMethodOptions {
  // A point lies in a region of slope s when the local slope of log sigma against log tau
  // (least squares over the point and its two neighbours) is within this of s.
  double slope_tolerance = 0.1;
  // A region needs at least this many consecutive points.
  std::size_t min_region_points = 3;
  // Points with fewer independent clusters are not used: their slope is mostly noise.
  std::size_t min_independent_clusters = 8;
};

// Each coefficient is read off where the curve has a region of its slope, in the fit units;
// empty where there is none:
//   Q: the line of slope -1 through the region, at tau = sqrt(3) s;
//   N: the line of slope -1/2, at tau = 1 s;
//   B: the minimum of the curve / 0.664, if it lies inside the curve (not at either end);
//   K: the line of slope +1/2, at tau = 3 s;
//   R: the line of slope +1, at tau = sqrt(2) s.
// Each line has the exact slope and passes through the region's points in the least-squares
// sense (log domain, weighted by clusters); the longest region counts if there are several
// (the one at shorter tau on a tie). A minimum that is a V between a falling and a rising line
// rather than a flat floor still gives B: an upper bound on it.
struct SlopeMethodCoefficients {
  std::optional<double> q_deg;
  std::optional<double> n_deg_per_sqrt_s;
  std::optional<double> b_dps;
  std::optional<double> k_dps_per_sqrt_s;
  std::optional<double> r_dps_per_s;

  [[nodiscard]] std::optional<double> operator[](AllanTerm term) const;
};

// Errors: fewer than 3 usable points, a bad option (tolerance not finite or <= 0,
// min_region_points < 2).
[[nodiscard]] Expected<SlopeMethodCoefficients> read_slope_method_coefficients(
    const AllanCurve& curve, const SlopeMethodOptions& options = {});

// Five lines as format_coefficient, "not found" where a coefficient is empty.
[[nodiscard]] std::string format_coefficients(const SlopeMethodCoefficients& c);

}  // namespace gyrogate::calib
