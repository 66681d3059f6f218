#include "calib/allan/allan_variance.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <random>
#include <vector>

#include "tests/support/normal_deviates.hpp"

namespace gyrogate::calib {
namespace {

using ::testing::ElementsAre;
using ::testing::HasSubstr;

using Normal = gyrogate::testing::NormalDeviates;

// White rate noise of density n (deg/sqrt(s)) at fs: per-sample standard deviation n sqrt(fs).
std::vector<double> WhiteNoise(std::size_t count, double n_deg_per_sqrt_s, double fs_hz,
                               std::uint64_t seed, double bias_dps = 0.0) {
  Normal normal(seed);
  std::vector<double> x(count);
  const double sigma = n_deg_per_sqrt_s * std::sqrt(fs_hz);
  for (double& v : x) v = bias_dps + sigma * normal();
  return x;
}

// Direct evaluation from cluster averages of the rate:
// sigma^2 = sum_k (mean(x[k+m .. k+2m-1]) - mean(x[k .. k+m-1]))^2 / (2 (N - 2m + 1)).
double BruteForceAdev(const std::vector<double>& x, std::size_t m) {
  const std::size_t n = x.size();
  double sum = 0.0;
  for (std::size_t k = 0; k + 2 * m <= n; ++k) {
    double first = 0.0, second = 0.0;
    for (std::size_t i = 0; i < m; ++i) {
      first += x[k + i];
      second += x[k + m + i];
    }
    const double d = (second - first) / static_cast<double>(m);
    sum += d * d;
  }
  return std::sqrt(sum / (2.0 * static_cast<double>(n - 2 * m + 1)));
}

AllanCurve Curve(const std::vector<double>& x, double fs, const AllanOptions& options = {}) {
  Expected<AllanCurve> curve = compute_allan_deviation(x, fs, options);
  EXPECT_TRUE(curve.ok()) << (curve.ok() ? "" : curve.error().message());
  return curve.ok() ? curve.value() : AllanCurve{};
}

TEST(AllanVariance, MatchesHandComputedValuesOnATinySeries) {
  // theta (in samples) = 0, 1, 3, 6, 10, 12.
  // m = 1: second differences 1, 1, 1, -2 -> sigma^2 = 7 / (2 * 1 * 4) = 0.875.
  // m = 2: second differences 4, 1 -> sigma^2 = 17 / (2 * 4 * 2) = 1.0625.
  const std::vector<double> x = {1.0, 2.0, 3.0, 4.0, 2.0};
  const AllanCurve curve = Curve(x, 2.0);
  ASSERT_EQ(curve.points.size(), 2u);
  EXPECT_EQ(curve.sample_count, 5u);
  EXPECT_DOUBLE_EQ(curve.sample_rate_hz, 2.0);

  const AllanPoint& p1 = curve.points[0];
  EXPECT_EQ(p1.cluster_size, 1u);
  EXPECT_DOUBLE_EQ(p1.tau_s, 0.5);
  EXPECT_NEAR(p1.avar_dps2(), 0.875, 1e-14);
  EXPECT_EQ(p1.independent_clusters, 5u);
  EXPECT_EQ(p1.overlapping_terms, 4u);
  EXPECT_DOUBLE_EQ(p1.relative_error, 1.0 / std::sqrt(8.0));
  EXPECT_DOUBLE_EQ(p1.adev_low_dps(), p1.adev_dps * (1.0 - 1.0 / std::sqrt(8.0)));
  EXPECT_DOUBLE_EQ(p1.adev_high_dps(), p1.adev_dps * (1.0 + 1.0 / std::sqrt(8.0)));

  const AllanPoint& p2 = curve.points[1];
  EXPECT_EQ(p2.cluster_size, 2u);
  EXPECT_DOUBLE_EQ(p2.tau_s, 1.0);
  EXPECT_NEAR(p2.avar_dps2(), 1.0625, 1e-14);
  EXPECT_EQ(p2.independent_clusters, 2u);
  EXPECT_EQ(p2.overlapping_terms, 2u);
  EXPECT_DOUBLE_EQ(p2.relative_error, 1.0 / std::sqrt(2.0));
}

TEST(AllanVariance, ThreeSamplesGiveOnePointOfTwoTerms) {
  const AllanCurve curve = Curve({1.0, 4.0, 2.0}, 1.0);
  ASSERT_EQ(curve.points.size(), 1u);
  EXPECT_NEAR(curve.points[0].avar_dps2(), (9.0 + 4.0) / 4.0, 1e-14);  // (3^2 + (-2)^2) / (2 * 2)
  EXPECT_EQ(curve.points[0].overlapping_terms, 2u);
  // Four samples: m = 2 would have one term (L - 2m = 1), so only m = 1 is made.
  EXPECT_EQ(Curve({1.0, 4.0, 2.0, 3.0}, 1.0).points.size(), 1u);
}

TEST(AllanVariance, MatchesClusterAverageFormulaOnLogSpacedTimes) {
  const std::vector<double> x = WhiteNoise(3001, 0.02, 50.0, 11, 0.7);
  AllanOptions options;
  options.spacing = ClusterSpacing::kLogarithmic;
  options.points_per_decade = 7;
  const AllanCurve curve = Curve(x, 50.0, options);
  ASSERT_EQ(curve.points.size(), log_cluster_sizes(1500, 7).size());
  for (const AllanPoint& p : curve.points) {
    EXPECT_NEAR(p.adev_dps / BruteForceAdev(x, p.cluster_size), 1.0, 1e-10) << p.cluster_size;
    EXPECT_DOUBLE_EQ(p.tau_s, static_cast<double>(p.cluster_size) / 50.0);
  }
}

TEST(AllanVariance, WhiteNoiseFollowsNOverSqrtTau) {
  constexpr double kN = 0.01;  // deg/sqrt(s)
  constexpr double kFs = 100.0;
  const std::vector<double> x = WhiteNoise(std::size_t{1} << 20, kN, kFs, 42);
  const AllanCurve curve = Curve(x, kFs);
  ASSERT_EQ(curve.points.size(), 19u);  // m = 1 .. 2^18 (2^19 has one term: dropped)
  int checked = 0;
  for (const AllanPoint& p : curve.points) {
    const double expected = kN / std::sqrt(p.tau_s);
    const double ratio = p.adev_dps / expected;
    EXPECT_LT(std::abs(ratio - 1.0), 3.0 * p.relative_error) << "tau " << p.tau_s;
    if (p.independent_clusters >= 1000) {
      EXPECT_NEAR(ratio, 1.0, 0.03) << "tau " << p.tau_s;
      ++checked;
    }
  }
  EXPECT_EQ(checked, 11);  // m = 1 .. 1024
}

TEST(AllanVariance, ConstantBiasChangesNothing) {
  // 1000 deg/s of bias over 2^20 samples: the integrated angle would reach 10^7 deg.
  const std::vector<double> plain = WhiteNoise(std::size_t{1} << 20, 1e-4, 200.0, 5);
  std::vector<double> biased = plain;
  for (double& v : biased) v += 1000.0;
  const AllanCurve a = Curve(plain, 200.0);
  const AllanCurve b = Curve(biased, 200.0);
  ASSERT_EQ(a.points.size(), b.points.size());
  // Relative to the expected N / sqrt(tau): a point of few terms may come out near zero.
  for (std::size_t j = 0; j < a.points.size(); ++j) {
    EXPECT_NEAR(b.points[j].adev_dps, a.points[j].adev_dps,
                1e-9 * 1e-4 / std::sqrt(a.points[j].tau_s))
        << j;
  }
}

TEST(AllanVariance, ThreadCountDoesNotChangeTheResult) {
  const std::vector<double> x = WhiteNoise(std::size_t{1} << 20, 0.003, 1000.0, 8, -0.2);
  AllanOptions options;
  options.threads = 1;
  const AllanCurve one = Curve(x, 1000.0, options);
  for (unsigned threads : {2u, 3u, 4u}) {
    options.threads = threads;
    const AllanCurve more = Curve(x, 1000.0, options);
    ASSERT_EQ(more.points.size(), one.points.size());
    for (std::size_t j = 0; j < one.points.size(); ++j) {
      EXPECT_NEAR(more.points[j].adev_dps / one.points[j].adev_dps, 1.0, 1e-12)
          << threads << " threads, point " << j;
    }
  }
}

TEST(AllanVariance, OctaveAndLogClusterSizes) {
  EXPECT_THAT(octave_cluster_sizes(0), ElementsAre());
  EXPECT_THAT(octave_cluster_sizes(1), ElementsAre(1u));
  EXPECT_THAT(octave_cluster_sizes(100), ElementsAre(1u, 2u, 4u, 8u, 16u, 32u, 64u));
  EXPECT_THAT(log_cluster_sizes(100, 4), ElementsAre(1u, 2u, 3u, 6u, 10u, 18u, 32u, 56u, 100u));
  EXPECT_THAT(log_cluster_sizes(12, 10), ElementsAre(1u, 2u, 3u, 4u, 5u, 6u, 8u, 10u));
  EXPECT_THAT(log_cluster_sizes(1000, 1), ElementsAre(1u, 10u, 100u, 1000u));
  EXPECT_THAT(log_cluster_sizes(1000, 0), ElementsAre());
}

TEST(AllanVariance, MaxTauLimitsTheClusterTimes) {
  const std::vector<double> x = WhiteNoise(5000, 0.01, 100.0, 3);  // 50 s
  AllanOptions options;
  options.max_tau_s = 10.0;
  const AllanCurve octave = Curve(x, 100.0, options);
  ASSERT_FALSE(octave.points.empty());
  EXPECT_DOUBLE_EQ(octave.points.back().tau_s, 5.12);  // m = 512 <= 1000

  options.spacing = ClusterSpacing::kLogarithmic;
  options.points_per_decade = 5;
  const AllanCurve log = Curve(x, 100.0, options);
  ASSERT_FALSE(log.points.empty());
  EXPECT_DOUBLE_EQ(log.points.back().tau_s, 10.0);  // m = 1000 = 10^3
  EXPECT_EQ(log.points.size(), 16u);                // round(10^(i/5)), i = 0..15

  options.max_tau_s = 25.0;  // exactly half the recording
  EXPECT_TRUE(compute_allan_deviation(x, 100.0, options).ok());
}

TEST(AllanVariance, ListedClusterTimesAreRoundedToWholeSamples) {
  const std::vector<double> x = WhiteNoise(2000, 0.01, 100.0, 4);
  AllanOptions options;
  options.spacing = ClusterSpacing::kList;
  options.cluster_times_s = {1.0, 0.012, 0.0101, 9.99};  // m = 100, 1, 1, 999
  const AllanCurve curve = Curve(x, 100.0, options);
  ASSERT_EQ(curve.points.size(), 3u);
  EXPECT_EQ(curve.points[0].cluster_size, 1u);
  EXPECT_EQ(curve.points[1].cluster_size, 100u);
  EXPECT_EQ(curve.points[2].cluster_size, 999u);
  EXPECT_DOUBLE_EQ(curve.points[1].tau_s, 1.0);
  EXPECT_NEAR(curve.points[1].adev_dps / BruteForceAdev(x, 100), 1.0, 1e-10);
}

std::string ErrorOf(const std::vector<double>& x, double fs, const AllanOptions& options = {}) {
  Expected<AllanCurve> curve = compute_allan_deviation(x, fs, options);
  EXPECT_FALSE(curve.ok());
  return curve.ok() ? std::string() : curve.error().message();
}

TEST(AllanVariance, RejectsTooFewSamples) {
  EXPECT_THAT(ErrorOf({}, 100.0), HasSubstr("rate_dps: has 0 samples"));
  EXPECT_THAT(ErrorOf({1.0}, 100.0),
              HasSubstr("has 1 samples; the Allan variance needs at least 3"));
  EXPECT_THAT(ErrorOf({1.0, 2.0}, 100.0), HasSubstr("has 2 samples"));
}

TEST(AllanVariance, RejectsNonFiniteSamplesNamingTheIndex) {
  std::vector<double> x(1000, 0.5);
  x[737] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THAT(ErrorOf(x, 100.0), HasSubstr("rate_dps[737]: is nan"));
  x[737] = 0.5;
  x[12] = -std::numeric_limits<double>::infinity();
  EXPECT_THAT(ErrorOf(x, 100.0), HasSubstr("rate_dps[12]: is -inf; every sample must be finite"));
  // A long series, so the check runs on several threads.
  std::vector<double> y(std::size_t{1} << 19, 0.5);
  y[400000] = std::numeric_limits<double>::infinity();
  AllanOptions options;
  options.threads = 2;
  EXPECT_THAT(ErrorOf(y, 100.0, options), HasSubstr("rate_dps[400000]: is inf"));
}

TEST(AllanVariance, RejectsABadSampleRate) {
  const std::vector<double> x(100, 0.0);
  EXPECT_THAT(ErrorOf(x, 0.0), HasSubstr("sample_rate_hz: is 0; it must be finite and > 0"));
  EXPECT_THAT(ErrorOf(x, -5.0), HasSubstr("sample_rate_hz: is -5"));
  EXPECT_THAT(ErrorOf(x, std::numeric_limits<double>::quiet_NaN()),
              HasSubstr("sample_rate_hz: is nan"));
  EXPECT_THAT(ErrorOf(x, std::numeric_limits<double>::infinity()),
              HasSubstr("sample_rate_hz: is inf"));
}

TEST(AllanVariance, RejectsARecordingShorterThanTheLongestClusterTime) {
  const std::vector<double> x(1000, 0.0);  // 10 s at 100 Hz
  AllanOptions options;
  options.max_tau_s = 6.0;
  EXPECT_EQ(ErrorOf(x, 100.0, options),
            "rate_dps: recording too short: 1000 samples (10 s at 100 Hz); the longest cluster "
            "time asked for, max_tau_s = 6 s, needs at least 1200 samples (12 s)");
  options.spacing = ClusterSpacing::kLogarithmic;
  EXPECT_THAT(ErrorOf(x, 100.0, options), HasSubstr("recording too short: 1000 samples"));

  options.spacing = ClusterSpacing::kList;
  options.cluster_times_s = {1.0, 7.5};
  EXPECT_EQ(ErrorOf(x, 100.0, options),
            "cluster_times_s[1]: = 7.5 s needs a recording of at least 15 s (1500 samples); the "
            "series has 1000 samples (10 s at 100 Hz)");
}

TEST(AllanVariance, RejectsBadOptions) {
  const std::vector<double> x(1000, 0.0);
  AllanOptions options;
  options.max_tau_s = 0.005;
  EXPECT_THAT(ErrorOf(x, 100.0, options),
              HasSubstr("max_tau_s: = 0.005 s is shorter than one sample period (0.01 s"));
  options.max_tau_s = -1.0;
  EXPECT_THAT(ErrorOf(x, 100.0, options), HasSubstr("max_tau_s: is -1; it must be finite"));
  options.max_tau_s = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THAT(ErrorOf(x, 100.0, options), HasSubstr("max_tau_s: is nan"));

  options = {};
  options.spacing = ClusterSpacing::kLogarithmic;
  options.points_per_decade = 0;
  EXPECT_THAT(ErrorOf(x, 100.0, options), HasSubstr("points_per_decade: is 0; it must be >= 1"));

  options = {};
  options.spacing = ClusterSpacing::kList;
  EXPECT_THAT(ErrorOf(x, 100.0, options), HasSubstr("cluster_times_s: is empty"));
  options.cluster_times_s = {0.1, 0.001};
  EXPECT_THAT(ErrorOf(x, 100.0, options),
              HasSubstr("cluster_times_s[1]: = 0.001 s is shorter than one sample period"));
  options.cluster_times_s = {std::numeric_limits<double>::infinity()};
  EXPECT_THAT(ErrorOf(x, 100.0, options), HasSubstr("cluster_times_s[0]: is inf, not finite"));
}

}  // namespace
}  // namespace gyrogate::calib
