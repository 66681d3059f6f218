// One rate series analysed as `gyrocal allan` prints it: the overlapping Allan deviation curve,
// each point with the noise type that dominates it, its equivalent degrees of freedom and its
// chi-squared confidence interval; the weighted fit of Q, N, B, K, R with uncertainties; the
// slope method. Pure (no shared state), callable from any thread.
#pragma once

#include <optional>
#include <span>
#include <string>
#include <vector>

#include "base/expected.hpp"
#include "calib/allan/allan_confidence.hpp"
#include "calib/allan/allan_fit.hpp"
#include "calib/allan/allan_fit_uncertainty.hpp"
#include "calib/allan/allan_variance.hpp"

namespace gyrogate::calib {

struct AllanPointConfidence {
  AllanNoise noise = AllanNoise::kWhiteRate;  // what dominates the point (see analyse_allan)
  double edf = 1.0;                           // overlapping_adev_edf of that noise
  DeviationInterval interval;                 // one-sigma (68.27 %) chi-squared interval, deg/s
};

struct AllanAnalysis {
  AllanCurve curve;
  std::vector<AllanPointConfidence> confidence;  // one per curve point, same order
  // The weighted fit; empty when it fails (then fit_note says why).
  std::optional<AllanFit> fit;
  std::string fit_note;
  AllanCoefficientUncertainty uncertainty;
  // The slope method; all "not found" when it cannot run (then slope_note says why, e.g. too
  // few points with 8 clusters for a short recording).
  SlopeMethodCoefficients slope;
  std::string slope_note;
};

// Each point's noise, EDF and interval for a curve and its fit (nullptr: no fit), as
// analyse_allan assigns them (below); `uncertainty`, if not null, receives the fit's.
[[nodiscard]] std::vector<AllanPointConfidence> allan_point_confidence(
    const AllanCurve& curve, const AllanFit* fit, const AllanFitOptions& options = {},
    AllanCoefficientUncertainty* uncertainty = nullptr);

// The noise of a point: the term of the fit whose share of the model sigma^2 at the point's tau
// is the largest, among the terms the fit found and (once their uncertainty is known) found
// above twice their standard uncertainty; Q -> white angle, N -> white rate, B -> flicker rate,
// K and R -> random-walk rate. Without a fit: the local slope of the curve (least squares over
// the point and its neighbours): below -3/4 white angle, below -1/4 white rate, below +1/4
// flicker rate, else random-walk rate.
// Errors: those of compute_allan_deviation only; a failed fit or slope method is a note.
[[nodiscard]] Expected<AllanAnalysis> analyse_allan(std::span<const double> rate_dps,
                                                    double sample_rate_hz,
                                                    const AllanOptions& allan = {},
                                                    const AllanFitOptions& fit = {},
                                                    const SlopeMethodOptions& slope = {});

}  // namespace gyrogate::calib
