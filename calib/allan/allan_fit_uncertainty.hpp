// The standard uncertainty of the five fitted Allan coefficients (calib/allan/allan_fit.hpp), from
// the covariance of the weighted least-squares solution. Pure functions, callable from any thread.
#pragma once

#include <array>
#include <optional>
#include <span>

#include "calib/allan/allan_fit.hpp"
#include "calib/allan/allan_variance.hpp"

namespace gyrogate::calib {

// Per term, in the fit units of AllanCoefficients:
//  - a term the fit found (> 0): its one-sigma standard uncertainty;
//  - a term held at zero (at_zero): no standard uncertainty, but a one-sigma upper bound (the
//    largest coefficient the data allow at one sigma);
//  - a term not fitted: neither.
struct AllanCoefficientUncertainty {
  std::array<std::optional<double>, kAllanTermCount> standard;
  std::array<std::optional<double>, kAllanTermCount> upper_bound;
};

// Each point i of the curve (those the fit could use: >= 2 independent clusters, sigma^2 > 0
// and finite) is an estimate of the fitted sigma^2_i with variance 2 (sigma^2_i)^2 / edf_i
// (edf: one per point of the curve, from calib/allan/allan_confidence.hpp). The covariance of the
// fitted squares Q^2 .. R^2 is (A^T W A)^-1 over the terms found (W = 1 / that variance); the
// uncertainty of a coefficient c = sqrt(c^2) is sd(c^2) / (2 c). The bound of a term at zero is
// sqrt(sd(c^2)), sd taken with that term added to the terms found. Overlapping estimates at
// neighbouring cluster times are correlated, which this ignores: the uncertainties are those of
// independent points, a lower bound on the truth when points are dense (log spacing) and close
// to it on octave spacing.
// An empty result (all nullopt) when edf does not match the curve or the system is singular.
[[nodiscard]] AllanCoefficientUncertainty allan_fit_uncertainty(const AllanCurve& curve,
                                                                const AllanFit& fit,
                                                                const AllanFitOptions& options,
                                                                std::span<const double> edf);

}  // namespace gyrogate::calib
