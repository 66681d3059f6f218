#include "calib/allan/allan_analysis.hpp"

#include <cmath>

namespace gyrogate::calib {
namespace {

// A term names a region's noise only when found above this many standard uncertainties: the
// uncertainties treat the points as independent, and neighbouring octaves are not, so 2 sigma
// lets a spurious B or K of a white-noise recording through in about 1 run of 8 (3 sigma: 1 of
// 50; see the coverage test).
constexpr double kSignificance = 3.0;

AllanNoise NoiseOfTerm(AllanTerm term) {
  switch (term) {
    case AllanTerm::kQuantization:
      return AllanNoise::kWhiteAngle;
    case AllanTerm::kAngleRandomWalk:
      return AllanNoise::kWhiteRate;
    case AllanTerm::kBiasInstability:
      return AllanNoise::kFlickerRate;
    case AllanTerm::kRateRandomWalk:
    case AllanTerm::kRateRamp:
      return AllanNoise::kRandomWalkRate;
  }
  return AllanNoise::kWhiteRate;
}

// Local log-log slope at point i over i-1 .. i+1 (what exists of them).
double LocalSlope(const AllanCurve& curve, std::size_t i) {
  const std::size_t first = i == 0 ? 0 : i - 1;
  const std::size_t last = std::min(curve.points.size() - 1, i + 1);
  double sx = 0, sy = 0, sxx = 0, sxy = 0, n = 0;
  for (std::size_t j = first; j <= last; ++j) {
    const AllanPoint& p = curve.points[j];
    if (!(p.adev_dps > 0.0)) continue;
    const double x = std::log(p.tau_s), y = std::log(p.adev_dps);
    sx += x;
    sy += y;
    sxx += x * x;
    sxy += x * y;
    n += 1;
  }
  const double den = n * sxx - sx * sx;
  if (n < 2 || !(std::abs(den) > 0.0)) return -0.5;
  return (n * sxy - sx * sy) / den;
}

AllanNoise NoiseOfSlope(double slope) {
  if (slope < -0.75) return AllanNoise::kWhiteAngle;
  if (slope < -0.25) return AllanNoise::kWhiteRate;
  if (slope < 0.25) return AllanNoise::kFlickerRate;
  return AllanNoise::kRandomWalkRate;
}

// The per-point noise and interval, from the fit's terms that count (see the header).
std::vector<AllanPointConfidence> Confidence(const AllanCurve& curve, const AllanFit* fit,
                                             const std::array<bool, kAllanTermCount>& counts) {
  std::vector<AllanPointConfidence> out;
  bool any = false;
  for (bool c : counts) any = any || c;
  for (std::size_t i = 0; i < curve.points.size(); ++i) {
    const AllanPoint& p = curve.points[i];
    AllanPointConfidence c;
    if (fit != nullptr && any) {
      double best = -1.0;
      for (AllanTerm t : kAllanTerms) {
        if (!counts[static_cast<std::size_t>(t)]) continue;
        AllanCoefficients only;
        only[t] = fit->coefficients[t];
        const double share = model_allan_variance(only, p.tau_s);
        if (share > best) {
          best = share;
          c.noise = NoiseOfTerm(t);
        }
      }
    } else {
      c.noise = NoiseOfSlope(LocalSlope(curve, i));
    }
    c.edf = overlapping_adev_edf(c.noise, curve.sample_count, p.cluster_size);
    c.interval = c.noise == AllanNoise::kWhiteRate
                     ? white_rate_interval(p.adev_dps, curve.sample_count, p.cluster_size)
                     : chi_squared_interval(p.adev_dps, c.edf);
    out.push_back(c);
  }
  return out;
}

std::vector<double> Edfs(const std::vector<AllanPointConfidence>& confidence) {
  std::vector<double> edf;
  for (const AllanPointConfidence& c : confidence) edf.push_back(c.edf);
  return edf;
}

}  // namespace

std::vector<AllanPointConfidence> allan_point_confidence(const AllanCurve& curve,
                                                         const AllanFit* fit,
                                                         const AllanFitOptions& options,
                                                         AllanCoefficientUncertainty* uncertainty) {
  // Pass 1: every term the fit found counts; pass 2: only those found above kSignificance sigma.
  std::array<bool, kAllanTermCount> counts{};
  if (fit != nullptr) {
    for (AllanTerm t : kAllanTerms) {
      const auto j = static_cast<std::size_t>(t);
      counts[j] = options.fit_term[j] && !fit->at_zero[j] && fit->coefficients[t] > 0.0;
    }
  }
  std::vector<AllanPointConfidence> confidence = Confidence(curve, fit, counts);
  if (fit == nullptr) return confidence;
  AllanCoefficientUncertainty u = allan_fit_uncertainty(curve, *fit, options, Edfs(confidence));
  std::array<bool, kAllanTermCount> significant = counts;
  bool any = false;
  for (AllanTerm t : kAllanTerms) {
    const auto j = static_cast<std::size_t>(t);
    if (counts[j] && u.standard[j] && fit->coefficients[t] <= kSignificance * *u.standard[j]) {
      significant[j] = false;
    }
    any = any || significant[j];
  }
  confidence = Confidence(curve, fit, any ? significant : counts);
  if (uncertainty != nullptr) {
    *uncertainty = allan_fit_uncertainty(curve, *fit, options, Edfs(confidence));
  }
  return confidence;
}

Expected<AllanAnalysis> analyse_allan(std::span<const double> rate_dps, double sample_rate_hz,
                                      const AllanOptions& allan, const AllanFitOptions& fit,
                                      const SlopeMethodOptions& slope) {
  auto curve = compute_allan_deviation(rate_dps, sample_rate_hz, allan);
  if (!curve) return curve.error();
  AllanAnalysis a;
  a.curve = std::move(curve).value();
  auto fitted = fit_allan_coefficients(a.curve, fit);
  if (fitted) {
    a.fit = std::move(fitted).value();
  } else {
    a.fit_note = fitted.error().message();
  }
  auto slopes = read_slope_method_coefficients(a.curve, slope);
  if (slopes) {
    a.slope = slopes.value();
  } else {
    a.slope_note = slopes.error().message();
  }
  a.confidence = allan_point_confidence(a.curve, a.fit ? &*a.fit : nullptr, fit, &a.uncertainty);
  return a;
}

}  // namespace gyrogate::calib
