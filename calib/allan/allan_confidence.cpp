#include "calib/allan/allan_confidence.hpp"

#include <gsl/gsl_cdf.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>

namespace gyrogate::calib {

std::string_view noise_name(AllanNoise noise) {
  switch (noise) {
    case AllanNoise::kWhiteAngle:
      return "white angle (Q)";
    case AllanNoise::kWhiteRate:
      return "white rate (N)";
    case AllanNoise::kFlickerRate:
      return "flicker rate (B)";
    case AllanNoise::kRandomWalkRate:
      return "random-walk rate (K)";
  }
  return "?";
}

std::string_view noise_symbol(AllanNoise noise) {
  switch (noise) {
    case AllanNoise::kWhiteAngle:
      return "Q";
    case AllanNoise::kWhiteRate:
      return "N";
    case AllanNoise::kFlickerRate:
      return "B";
    case AllanNoise::kRandomWalkRate:
      return "K";
  }
  return "?";
}

namespace {

// The p-quantile of chi-squared with nu degrees of freedom. GSL's inverse fails for nu in the
// millions (10^7 samples at m = 1), where the Wilson-Hilferty cube is exact to about 1e-7
// relative; it takes over above 10^4 (there already better than 1e-5).
double ChiSquaredQuantile(double p, double nu) {
  if (nu <= 1e4) return gsl_cdf_chisq_Pinv(p, nu);
  const double z = gsl_cdf_ugaussian_Pinv(p);
  const double a = 2.0 / (9.0 * nu);
  const double c = 1.0 - a + z * std::sqrt(a);
  return nu * c * c * c;
}

// The second difference at lag m of white rate noise is the rate filtered by
// h = (-1 x m, +1 x m), whose autocorrelation is R(j) = 2m - 3|j| for |j| <= m, |j| - 2m for
// m <= |j| <= 2m, 0 beyond (times the rate variance).
double Autocorrelation(long j, long m) {
  j = std::labs(j);
  if (j <= m) return 2.0 * static_cast<double>(m) - 3.0 * static_cast<double>(j);
  if (j <= 2 * m) return static_cast<double>(j) - 2.0 * static_cast<double>(m);
  return 0.0;
}

// The first three cumulants of S = sum of the M = N + 1 - 2m squared second differences of
// Gaussian white rate noise of unit variance, S a quadratic form in Gaussians with the Toeplitz
// covariance C = [R(k - l)]: k1 = tr C, k2 = 2 tr C^2, k3 = 8 tr C^3. tr C^3 is a sum over two
// lags (a, b); beyond m = 16 it runs on a grid of step m / 16 (R is piecewise linear, so the
// Riemann sum is off by about 1 %, which moves the quantiles far less).
struct Cumulants {
  double k1 = 0.0, k2 = 0.0, k3 = 0.0;
};
Cumulants WhiteRateCumulants(std::size_t samples, std::size_t m_size) {
  const auto m = static_cast<long>(m_size);
  const auto terms = static_cast<long>(samples + 1 - 2 * m_size);
  Cumulants c;
  c.k1 = static_cast<double>(terms) * Autocorrelation(0, m);
  double tr2 = 0.0;
  const long reach = std::min(2 * m, terms - 1);
  for (long a = -reach; a <= reach; ++a) {
    const double r = Autocorrelation(a, m);
    tr2 += static_cast<double>(terms - std::labs(a)) * r * r;
  }
  c.k2 = 2.0 * tr2;
  const long step = std::max(1L, m / 16);
  const long grid = reach / step;
  double tr3 = 0.0;
  for (long ia = -grid; ia <= grid; ++ia) {
    const long a = ia * step;
    const double ra = Autocorrelation(a, m);
    for (long ib = -grid; ib <= grid; ++ib) {
      const long b = ib * step;
      const long lo = std::min({0L, a, a + b}), hi = std::max({0L, a, a + b});
      const long count = terms - (hi - lo);
      if (count <= 0) continue;
      tr3 += static_cast<double>(count) * ra * Autocorrelation(b, m) * Autocorrelation(a + b, m);
    }
  }
  c.k3 = 8.0 * tr3 * static_cast<double>(step) * static_cast<double>(step);
  return c;
}

double WhiteRateEdf(std::size_t samples, std::size_t m) {
  const Cumulants c = WhiteRateCumulants(samples, m);
  return 2.0 * c.k1 * c.k1 / c.k2;
}

}  // namespace

double overlapping_adev_edf(AllanNoise noise, std::size_t samples, std::size_t m) {
  const double n = static_cast<double>(samples) + 1.0;  // angle (phase) points
  const double md = static_cast<double>(m);
  double edf = 1.0;
  switch (noise) {
    case AllanNoise::kWhiteAngle:
      edf = (n + 1.0) * (n - 2.0 * md) / (2.0 * (n - md));
      break;
    case AllanNoise::kWhiteRate:
      edf = WhiteRateEdf(samples, m);
      break;
    case AllanNoise::kFlickerRate:
      // m = 1: 2 (N - 2)^2 / (2.3 N - 4.9) (Stein 1985; some codes drop the square).
      edf = m == 1 ? 2.0 * (n - 2.0) * (n - 2.0) / (2.3 * n - 4.9)
                   : 5.0 * n * n / (4.0 * md * (n + 3.0 * md));
      break;
    case AllanNoise::kRandomWalkRate:
      edf = (n - 2.0) / (md * (n - 3.0) * (n - 3.0)) *
            ((n - 1.0) * (n - 1.0) - 3.0 * md * (n - 1.0) + 4.0 * md * md);
      break;
  }
  const double terms = n - 2.0 * md;
  if (!std::isfinite(edf)) return 1.0;
  return std::clamp(edf, 1.0, std::max(1.0, terms));
}

DeviationInterval white_rate_interval(double adev, std::size_t samples, std::size_t m,
                                      double confidence) {
  const Cumulants c = WhiteRateCumulants(samples, m);
  if (!(c.k3 > 0.0)) return chi_squared_interval(adev, 2.0 * c.k1 * c.k1 / c.k2, confidence);
  const double nu = 8.0 * c.k2 * c.k2 * c.k2 / (c.k3 * c.k3);
  const double scale = std::sqrt(c.k2 / (2.0 * nu)) / c.k1;
  const double tail = (1.0 - confidence) / 2.0;
  // Quantiles of S / E S: 1 + scale (chi2_nu - nu); the lower one can fall to or below zero
  // for very few degrees of freedom, where the upper bound of sigma then has no finite limit.
  const double z_low = 1.0 + scale * (ChiSquaredQuantile(tail, nu) - nu);
  const double z_high = 1.0 + scale * (ChiSquaredQuantile(1.0 - tail, nu) - nu);
  const double high = z_low > 0.0 ? adev / std::sqrt(z_low) : HUGE_VAL;
  return {adev / std::sqrt(z_high), high};
}

DeviationInterval chi_squared_interval(double adev, double edf, double confidence) {
  const double tail = (1.0 - confidence) / 2.0;
  const double chi2_low = ChiSquaredQuantile(tail, edf);
  const double chi2_high = ChiSquaredQuantile(1.0 - tail, edf);
  const double var = adev * adev;
  return {std::sqrt(edf * var / chi2_high), std::sqrt(edf * var / chi2_low)};
}

}  // namespace gyrogate::calib
