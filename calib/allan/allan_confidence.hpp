// Confidence intervals of an overlapping Allan deviation: the chi-squared distribution with the
// equivalent degrees of freedom (EDF) of the noise type that dominates each cluster time
// (IEEE Std 952-1997 Annex C; the EDF formulas of NIST SP 1065, Table 5, after Stein 1985).
// Pure functions, callable from any thread.
#pragma once

#include <cstddef>
#include <string_view>

namespace gyrogate::calib {

// The power-law noise that dominates a region of the curve, named for a gyro (the rate is the
// "frequency", the integrated angle the "phase" of SP 1065). alpha: the exponent of f in the
// power spectral density of the rate.
enum class AllanNoise {
  kWhiteAngle,      // quantisation Q, white phase (alpha = +2), ADEV slope -1
  kWhiteRate,       // angle random walk N, white frequency (alpha = 0), slope -1/2
  kFlickerRate,     // bias instability B, flicker frequency (alpha = -1), slope 0
  kRandomWalkRate,  // rate random walk K (and rate ramp R), random-walk frequency (alpha = -2),
                    // slope +1/2 (R: +1, given the random walk's EDF, the fewest of all)
};

// "white angle (Q)", "white rate (N)", ...
[[nodiscard]] std::string_view noise_name(AllanNoise noise);
// "Q", "N", "B", "K"
[[nodiscard]] std::string_view noise_symbol(AllanNoise noise);

// The EDF of the overlapping Allan variance at cluster size m from a series of `samples` rate
// samples (samples + 1 angle points, the N of SP 1065 Table 5) for the given noise. Needs
// 1 <= m and 2 m <= samples - 1 (two terms or more); returns at least 1 (the approximations dip
// below 1 only at the last cluster sizes, where one degree of freedom is the honest floor) and
// at most the number of terms samples + 1 - 2 m.
// White rate is computed exactly (2 (E S)^2 / var S of the sum S of squared second differences
// of Gaussian white noise, see white_rate_interval); the others are Table 5's formulas.
[[nodiscard]] double overlapping_adev_edf(AllanNoise noise, std::size_t samples, std::size_t m);

// The central interval of probability `confidence` (default: one sigma, 0.6827) of a deviation
// estimated as `adev` with `edf` degrees of freedom: sigma^2 in
// [edf s^2 / chi2(1 - (1 - c)/2, edf), edf s^2 / chi2((1 - c)/2, edf)] (SP 1065 eq. 45), as
// deviations. edf > 0, 0 < confidence < 1.
struct DeviationInterval {
  double low = 0.0;
  double high = 0.0;
};
inline constexpr double kOneSigmaConfidence = 0.6826894921370859;
[[nodiscard]] DeviationInterval chi_squared_interval(double adev, double edf,
                                                     double confidence = kOneSigmaConfidence);

// The interval of a white-rate point: the distribution of S / E S (S the sum of squared second
// differences of Gaussian white noise, a quadratic form with known cumulants k1, k2, k3) taken
// as a shifted, scaled chi-squared with the same three cumulants (Pearson's approximation,
// nu = 8 k2^3 / k3^2). The plain chi-squared with edf = 2 k1^2 / k2 matches two cumulants only
// and covers 73 % instead of 68 % at the last octave (edf 4); this one stays within 1 %
// (tests/calib/allan_analysis_test.cpp). `high` is HUGE_VAL when it has no finite limit.
[[nodiscard]] DeviationInterval white_rate_interval(double adev, std::size_t samples, std::size_t m,
                                                    double confidence = kOneSigmaConfidence);

}  // namespace gyrogate::calib
