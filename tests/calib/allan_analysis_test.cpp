// The confidence intervals of the Allan curve: EDF formulas, chi-squared intervals, and their
// coverage on simulated white noise; the fit's uncertainties; small inputs.
#include "calib/allan/allan_analysis.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <vector>

#include "calib/sim/normal_source.hpp"

namespace gyrogate::calib {
namespace {

std::vector<double> WhiteNoise(std::size_t count, double sigma_dps, std::uint64_t seed) {
  NormalSource normal(seed);
  std::vector<double> x(count);
  for (double& v : x) v = sigma_dps * normal.normal();
  return x;
}

TEST(AllanConfidence, EdfFormulasOfSp1065Table5) {
  // N = 1025 angle points (1024 samples), m = 4, by hand from SP 1065 Table 5.
  const double n = 1025.0, m = 4.0;
  // White rate: the exact sum, close to Table 5's approximation where that one holds (small m).
  EXPECT_NEAR(overlapping_adev_edf(AllanNoise::kWhiteRate, 1024, 4) /
                  ((3.0 * (n - 1.0) / (2.0 * m) - 2.0 * (n - 2.0) / n) * 64.0 / 69.0),
              1.0, 0.02);
  // By hand, 4 samples, m = 1: M = 3 differences y[k+1] - y[k], R(0) = 2, R(1) = -1:
  // edf = M^2 R0^2 / (M R0^2 + 2 (M - 1) R1^2) = 36 / 16.
  EXPECT_NEAR(overlapping_adev_edf(AllanNoise::kWhiteRate, 4, 1),
              9.0 * 4.0 / (3.0 * 4.0 + 4.0 * 1.0), 1e-12);
  EXPECT_NEAR(overlapping_adev_edf(AllanNoise::kFlickerRate, 1024, 4),
              5.0 * n * n / (4.0 * m * (n + 3.0 * m)), 1e-9);
  EXPECT_NEAR(overlapping_adev_edf(AllanNoise::kFlickerRate, 1024, 1),
              2.0 * (n - 2.0) * (n - 2.0) / (2.3 * n - 4.9), 1e-9);
  EXPECT_NEAR(overlapping_adev_edf(AllanNoise::kRandomWalkRate, 1024, 4),
              (n - 2.0) / (m * (n - 3.0) * (n - 3.0)) *
                  ((n - 1.0) * (n - 1.0) - 3.0 * m * (n - 1.0) + 4.0 * m * m),
              1e-9);
  EXPECT_NEAR(overlapping_adev_edf(AllanNoise::kWhiteAngle, 1024, 4),
              (n + 1.0) * (n - 2.0 * m) / (2.0 * (n - m)), 1e-9);
  // Never below 1, never above the number of terms.
  EXPECT_GE(overlapping_adev_edf(AllanNoise::kRandomWalkRate, 1024, 511), 1.0);
  EXPECT_LE(overlapping_adev_edf(AllanNoise::kWhiteAngle, 1024, 511), 3.0);
}

TEST(AllanConfidence, ChiSquaredIntervalIsAsymmetricForFewDegreesOfFreedom) {
  // 3 degrees of freedom: chi2 quantiles 1.0 (0.1587) ~ 0.9784... and 3.53 (0.8413); the upper
  // side is far longer than the lower one, unlike the symmetric 1/sqrt(2(K-1)).
  const DeviationInterval i = chi_squared_interval(1.0, 3.0);
  EXPECT_LT(i.low, 1.0);
  EXPECT_GT(i.high, 1.0);
  EXPECT_GT(i.high - 1.0, 2.0 * (1.0 - i.low));
  // Millions of degrees of freedom (10^7 samples at m = 1): finite, and continuous across the
  // switch to the Wilson-Hilferty approximation at 10^4.
  const DeviationInterval huge = chi_squared_interval(1.0, 6.6e6);
  EXPECT_NEAR(huge.high - 1.0, 1.0 / std::sqrt(2.0 * 6.6e6), 1e-6);
  const DeviationInterval below = chi_squared_interval(1.0, 1e4 - 1e-6);
  const DeviationInterval above = chi_squared_interval(1.0, 1e4 + 1e-6);
  EXPECT_NEAR(below.low, above.low, 1e-6);
  EXPECT_NEAR(below.high, above.high, 1e-6);
  // Large edf: close to +-1/sqrt(2 edf).
  const DeviationInterval wide = chi_squared_interval(2.0, 20000.0);
  EXPECT_NEAR(wide.high / 2.0 - 1.0, 1.0 / std::sqrt(40000.0), 1e-4);
  EXPECT_NEAR(1.0 - wide.low / 2.0, 1.0 / std::sqrt(40000.0), 1e-4);
}

// The demand: for white noise, each point's interval covers the true deviation in
// 68 % +- 5 % of 1000 seeded runs.
TEST(AllanConfidence, IntervalsCoverTheTruthInSixtyEightPercentOfWhiteNoiseRuns) {
  constexpr std::size_t kSamples = 1024;
  constexpr int kRuns = 1000;
  constexpr double kSigma = 0.05;  // deg/s per sample at 1 Hz: adev(m) = sigma / sqrt(m)
  std::vector<int> covered;
  std::vector<std::size_t> sizes;
  for (int run = 0; run < kRuns; ++run) {
    const std::vector<double> x = WhiteNoise(kSamples, kSigma, 1000 + run);
    auto a = analyse_allan(x, 1.0);
    ASSERT_TRUE(a.ok()) << a.error().message();
    const AllanAnalysis& r = a.value();
    if (run == 0) {
      for (const AllanPoint& p : r.curve.points) sizes.push_back(p.cluster_size);
      covered.assign(sizes.size(), 0);
    }
    ASSERT_EQ(r.curve.points.size(), sizes.size());
    for (std::size_t i = 0; i < sizes.size(); ++i) {
      const double truth = kSigma / std::sqrt(static_cast<double>(sizes[i]));
      const DeviationInterval& ci = r.confidence[i].interval;
      if (ci.low <= truth && truth <= ci.high) ++covered[i];
    }
  }
  ASSERT_EQ(sizes.size(), 9u);  // m = 1 .. 256 (511 would be m = 512: one term, dropped)
  for (std::size_t i = 0; i < sizes.size(); ++i) {
    const double share = covered[i] / static_cast<double>(kRuns);
    EXPECT_NEAR(share, 0.6827, 0.05) << "m = " << sizes[i];
  }
}

TEST(AllanConfidence, WhiteNoiseIsNamedWhiteRateAndNHasAnUncertainty) {
  const std::vector<double> x = WhiteNoise(1 << 16, 0.1, 7);
  auto a = analyse_allan(x, 100.0);
  ASSERT_TRUE(a.ok()) << a.error().message();
  ASSERT_TRUE(a.value().fit.has_value()) << a.value().fit_note;
  for (const AllanPointConfidence& c : a.value().confidence) {
    EXPECT_EQ(c.noise, AllanNoise::kWhiteRate);
  }
  const auto& u =
      a.value().uncertainty.standard[static_cast<std::size_t>(AllanTerm::kAngleRandomWalk)];
  ASSERT_TRUE(u.has_value());
  // N = sigma / sqrt(fs) = 0.01 deg/sqrt(s); its uncertainty is small but not zero, and the truth
  // lies within 4 of it.
  const double n = a.value().fit->coefficients.n_deg_per_sqrt_s;
  EXPECT_GT(*u, 0.0);
  EXPECT_LT(*u, 0.01 * n);
  EXPECT_NEAR(n, 0.01, 4.0 * *u + 1e-4);
}

TEST(AllanConfidence, PointsOfOneTermAreDropped) {
  auto curve = compute_allan_deviation(WhiteNoise(8, 1.0, 3), 1.0);
  ASSERT_TRUE(curve.ok());
  for (const AllanPoint& p : curve.value().points) EXPECT_GE(p.overlapping_terms, 2u);
  EXPECT_EQ(curve.value().points.back().cluster_size, 2u);  // m = 4 has one term with N = 8
}

TEST(AllanConfidence, TooFewSamplesForTheSlopeMethodStillGiveTheCurveAndTheFit) {
  auto a = analyse_allan(WhiteNoise(20, 1.0, 5), 10.0);
  ASSERT_TRUE(a.ok()) << a.error().message();
  EXPECT_FALSE(a.value().curve.points.empty());
  EXPECT_TRUE(a.value().fit.has_value()) << a.value().fit_note;
  EXPECT_FALSE(a.value().slope_note.empty());
  EXPECT_FALSE(a.value().slope.n_deg_per_sqrt_s.has_value());
}

}  // namespace
}  // namespace gyrogate::calib
