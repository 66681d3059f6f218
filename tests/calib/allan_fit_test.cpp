#include "calib/allan/allan_fit.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <numbers>
#include <random>
#include <vector>

#include "calib/allan/allan_variance.hpp"
#include "tests/support/normal_deviates.hpp"

namespace gyrogate::calib {
namespace {

using ::testing::HasSubstr;

// ---- Synthetic gyro noise, each process from its own fixed seed ----------------------------

using Normal = gyrogate::testing::NormalDeviates;

// White rate noise of density n (deg/sqrt(s)): sigma^2(tau) = n^2 / tau.
void AddWhiteNoise(std::vector<double>& rate, double n, double fs, std::uint64_t seed) {
  Normal normal(seed);
  const double sigma = n * std::sqrt(fs);
  for (double& r : rate) r += sigma * normal();
}

// A random walk of the rate, density k (deg/s/sqrt(s)): sigma^2(tau) = k^2 tau / 3.
void AddRateRandomWalk(std::vector<double>& rate, double k, double fs, std::uint64_t seed) {
  Normal normal(seed);
  const double step = k / std::sqrt(fs);
  double walk = 0.0;
  for (double& r : rate) {
    r += walk;
    walk += step * normal();
  }
}

// A first-order Gauss-Markov process of standard deviation sigma (deg/s) and correlation time
// tc (s), started stationary.
void AddGaussMarkov(std::vector<double>& rate, double sigma, double tc, double fs,
                    std::uint64_t seed) {
  Normal normal(seed);
  const double a = std::exp(-1.0 / (fs * tc));
  const double drive = sigma * std::sqrt(1.0 - a * a);
  double v = sigma * normal();
  for (double& r : rate) {
    r += v;
    v = a * v + drive * normal();
  }
}

// Its Allan variance for tc >> 1/fs (IEEE Std 952 Annex C, with q_c = 2 sigma^2 / tc):
// 2 sigma^2 tc / tau (1 - tc / (2 tau) (3 - 4 exp(-tau/tc) + exp(-2 tau/tc))).
double GaussMarkovAllanVariance(double sigma, double tc, double tau) {
  const double r = tau / tc;
  return 2.0 * sigma * sigma * tc / tau *
         (1.0 - (3.0 - 4.0 * std::exp(-r) + std::exp(-2.0 * r)) / (2.0 * r));
}

// Rounds the integrated angle to steps of q (deg) and differentiates it again: the angle error
// is uniform in +-q/2, white while the rate moves the angle by more than ~q/2 per sample, so
// sigma^2(tau) = q^2 / (4 tau^2) = 3 Q^2 / tau^2 with Q = q / sqrt(12).
std::vector<double> QuantiseAngle(const std::vector<double>& rate, double q, double fs) {
  std::vector<double> out(rate.size());
  long double angle = 0.0L;
  double previous = 0.0;
  for (std::size_t i = 0; i < rate.size(); ++i) {
    angle += rate[i] / fs;
    const double quantised = q * std::round(static_cast<double>(angle / q));
    out[i] = (quantised - previous) * fs;
    previous = quantised;
  }
  return out;
}

// Bias instability approximated by Gauss-Markov processes of equal sigma with correlation times
// log-spaced two per decade: a flicker (1/f) spectrum between the extreme corner frequencies.
struct Flicker {
  double sigma;
  std::vector<double> tc_s;

  void AddTo(std::vector<double>& rate, double fs, std::uint64_t seed) const {
    for (std::size_t j = 0; j < tc_s.size(); ++j)
      AddGaussMarkov(rate, sigma, tc_s[j], fs, seed + j);
  }
  double AllanVariance(double tau) const {
    double sum = 0.0;
    for (double tc : tc_s) sum += GaussMarkovAllanVariance(sigma, tc, tau);
    return sum;
  }
  // The B it represents: sigma_B^2 = (2 ln2 / pi) B^2 with sigma_B^2 the geometric mean of the
  // analytic Allan variance over its flat part, [3 tc_min, tc_max / 3].
  double B() const {
    double log_sum = 0.0;
    int count = 0;
    for (double tau = 3.0 * tc_s.front(); tau <= tc_s.back() / 3.0; tau *= 1.25, ++count) {
      log_sum += std::log(AllanVariance(tau));
    }
    return std::sqrt(std::exp(log_sum / count) / (2.0 * std::numbers::ln2 / std::numbers::pi));
  }
  // max / min of the analytic Allan deviation over the flat part.
  double Ripple() const {
    double lo = 1e300, hi = 0.0;
    for (double tau = 3.0 * tc_s.front(); tau <= tc_s.back() / 3.0; tau *= 1.25) {
      lo = std::min(lo, AllanVariance(tau));
      hi = std::max(hi, AllanVariance(tau));
    }
    return std::sqrt(hi / lo);
  }
};

std::vector<double> LogSpaced(double first, double last, int per_decade) {
  std::vector<double> values;
  for (double v = first; v <= last * (1.0 + 1e-9); v *= std::pow(10.0, 1.0 / per_decade)) {
    values.push_back(v);
  }
  return values;
}

AllanCurve CurveOf(const std::vector<double>& rate, double fs) {
  Expected<AllanCurve> curve = compute_allan_deviation(rate, fs);
  EXPECT_TRUE(curve.ok()) << (curve.ok() ? "" : curve.error().message());
  return curve.ok() ? curve.value() : AllanCurve{};
}

AllanFit FitOf(const AllanCurve& curve, const AllanFitOptions& options = {}) {
  Expected<AllanFit> fit = fit_allan_coefficients(curve, options);
  EXPECT_TRUE(fit.ok()) << (fit.ok() ? "" : fit.error().message());
  return fit.ok() ? fit.value() : AllanFit{};
}

SlopeMethodCoefficients SlopeOf(const AllanCurve& curve) {
  Expected<SlopeMethodCoefficients> slope = read_slope_method_coefficients(curve);
  EXPECT_TRUE(slope.ok()) << (slope.ok() ? "" : slope.error().message());
  return slope.ok() ? slope.value() : SlopeMethodCoefficients{};
}

// An exact curve of the model at log-spaced tau, every point with a million clusters.
AllanCurve ModelCurve(const AllanCoefficients& c, double first_tau, double last_tau) {
  AllanCurve curve;
  curve.sample_rate_hz = 1.0 / first_tau;
  for (double tau : LogSpaced(first_tau, last_tau, 10)) {
    AllanPoint p;
    p.tau_s = tau;
    p.adev_dps = std::sqrt(model_allan_variance(c, tau));
    p.independent_clusters = 1'000'000;
    p.overlapping_terms = 1'000'000;
    p.relative_error = 1.0 / std::sqrt(2.0 * (1e6 - 1.0));
    curve.points.push_back(p);
  }
  return curve;
}

constexpr double kFs = 100.0;                           // Hz
constexpr std::size_t kSamples = std::size_t{1} << 20;  // 2.9 h at 100 Hz

// ---- Units -----------------------------------------------------------------------------------

TEST(AllanUnits, ConversionFactorsAreExact) {
  EXPECT_EQ(arcsec_from_deg(1.0), 3600.0);
  EXPECT_EQ(deg_per_sqrt_hour_from_deg_per_sqrt_second(1.0), 60.0);
  EXPECT_EQ(deg_per_hour_from_deg_per_second(1.0), 3600.0);
  EXPECT_EQ(deg_per_hour_per_sqrt_hour_from_deg_per_second_per_sqrt_second(1.0), 216000.0);
  EXPECT_EQ(deg_per_hour_squared_from_deg_per_second_squared(1.0), 12960000.0);
  EXPECT_DOUBLE_EQ(deg_per_sqrt_hour_from_deg_per_sqrt_second(2.5e-3), 0.15);
  static_assert(deg_per_hour_from_deg_per_second(0.5) == 1800.0);
}

// Each datasheet unit read back off the model curve where the standard reads it, in hours:
// N [deg/sqrt(h)] is sigma [deg/h] at tau = 1 h; K [deg/h/sqrt(h)] is sigma at 3 h;
// R [deg/h^2] is sigma at sqrt(2) h; B [deg/h] is the floor / 0.664.
TEST(AllanUnits, DatasheetUnitsMatchTheCurveReadInHours) {
  constexpr double kHour = 3600.0;
  const auto sigma_deg_per_h = [](AllanCoefficients c, double tau_h) {
    return deg_per_hour_from_deg_per_second(std::sqrt(model_allan_variance(c, tau_h * kHour)));
  };
  AllanCoefficients n_only;
  n_only.n_deg_per_sqrt_s = 0.004;
  EXPECT_NEAR(sigma_deg_per_h(n_only, 1.0), deg_per_sqrt_hour_from_deg_per_sqrt_second(0.004),
              1e-12);
  AllanCoefficients k_only;
  k_only.k_dps_per_sqrt_s = 3e-5;
  EXPECT_NEAR(sigma_deg_per_h(k_only, 3.0),
              deg_per_hour_per_sqrt_hour_from_deg_per_second_per_sqrt_second(3e-5), 1e-12);
  AllanCoefficients r_only;
  r_only.r_dps_per_s = 2e-7;
  EXPECT_NEAR(sigma_deg_per_h(r_only, std::sqrt(2.0)),
              deg_per_hour_squared_from_deg_per_second_squared(2e-7), 1e-12);
  AllanCoefficients b_only;
  b_only.b_dps = 1e-3;
  EXPECT_NEAR(sigma_deg_per_h(b_only, 1.0) / kBiasInstabilityFactor,
              deg_per_hour_from_deg_per_second(1e-3), 1e-12);
  AllanCoefficients q_only;
  q_only.q_deg = 1e-4;  // sigma = sqrt(3) Q / tau: Q [deg] = sigma [deg/s] at tau = sqrt(3) s
  EXPECT_NEAR(std::sqrt(model_allan_variance(q_only, std::sqrt(3.0))), 1e-4, 1e-18);
  EXPECT_NEAR(arcsec_from_deg(1e-4), 0.36, 1e-15);
}

TEST(AllanUnits, PerTermNamesUnitsAndConversions) {
  EXPECT_EQ(term_symbol(AllanTerm::kQuantization), "Q");
  EXPECT_EQ(term_name(AllanTerm::kRateRandomWalk), "rate random walk");
  EXPECT_EQ(fit_unit(AllanTerm::kAngleRandomWalk), "deg/sqrt(s)");
  EXPECT_EQ(datasheet_unit(AllanTerm::kAngleRandomWalk), "deg/sqrt(h)");
  EXPECT_EQ(datasheet_unit(AllanTerm::kRateRandomWalk), "deg/h/sqrt(h)");
  EXPECT_EQ(datasheet_unit(AllanTerm::kRateRamp), "deg/h^2");
  EXPECT_EQ(to_datasheet_unit(AllanTerm::kQuantization, 2.0), 7200.0);
  EXPECT_EQ(to_datasheet_unit(AllanTerm::kAngleRandomWalk, 2.0), 120.0);
  EXPECT_EQ(to_datasheet_unit(AllanTerm::kBiasInstability, 2.0), 7200.0);
  EXPECT_EQ(to_datasheet_unit(AllanTerm::kRateRandomWalk, 2.0), 432000.0);
  EXPECT_EQ(to_datasheet_unit(AllanTerm::kRateRamp, 2.0), 25920000.0);
  AllanCoefficients c;
  c.k_dps_per_sqrt_s = 7.0;
  EXPECT_EQ(c[AllanTerm::kRateRandomWalk], 7.0);
  c[AllanTerm::kRateRamp] = 3.0;
  EXPECT_EQ(c.r_dps_per_s, 3.0);
}

TEST(AllanUnits, FormattingPrintsTheUnitBesideEveryFigure) {
  EXPECT_EQ(format_coefficient(AllanTerm::kAngleRandomWalk, 1.2e-3),
            "N  angle random walk   7.2000e-02 deg/sqrt(h)     (1.2000e-03 deg/sqrt(s))");
  EXPECT_EQ(format_coefficient(AllanTerm::kBiasInstability, std::nullopt),
            "B  bias instability    not found");
  AllanCoefficients c{1e-5, 1.2e-3, 2e-3, 7e-5, 1e-6};
  EXPECT_EQ(format_coefficients(c),
            "Q  quantisation noise  3.6000e-02 arcsec          (1.0000e-05 deg)\n"
            "N  angle random walk   7.2000e-02 deg/sqrt(h)     (1.2000e-03 deg/sqrt(s))\n"
            "B  bias instability    7.2000e+00 deg/h           (2.0000e-03 deg/s)\n"
            "K  rate random walk    1.5120e+01 deg/h/sqrt(h)   (7.0000e-05 deg/s/sqrt(s))\n"
            "R  rate ramp           1.2960e+01 deg/h^2         (1.0000e-06 deg/s^2)\n");
  SlopeMethodCoefficients s;
  s.b_dps = 2e-3;
  EXPECT_THAT(format_coefficients(s), HasSubstr("Q  quantisation noise  not found\n"));
  EXPECT_THAT(format_coefficients(s), HasSubstr("B  bias instability    7.2000e+00 deg/h "));
}

// ---- (a) The weighted non-negative fit -------------------------------------------------------

TEST(AllanFit, RecoversExactCoefficientsFromAnExactCurve) {
  const AllanCoefficients truth{2e-5, 1e-3, 5e-4, 2e-5, 1e-7};
  const AllanFit fit = FitOf(ModelCurve(truth, 0.01, 1e5));
  for (AllanTerm term : kAllanTerms) {
    EXPECT_NEAR(fit.coefficients[term] / truth[term], 1.0, 1e-6) << term_name(term);
    EXPECT_FALSE(fit.at_zero[static_cast<std::size_t>(term)]);
  }
  EXPECT_EQ(fit.points_used, 71u);
  EXPECT_LT(fit.relative_rms_misfit, 1e-9);
}

TEST(AllanFit, HoldsAbsentTermsAtZeroInsteadOfGoingNegative) {
  // An unconstrained fit of N-only data with a K term would scatter K^2 around zero.
  AllanCoefficients truth;
  truth.n_deg_per_sqrt_s = 1e-3;
  AllanCurve curve = ModelCurve(truth, 0.01, 1000.0);
  for (std::size_t i = 0; i < curve.points.size(); ++i) {
    curve.points[i].adev_dps *= 1.0 - 0.002 * static_cast<double>(i);  // bends down: K^2 < 0
  }
  const AllanFit fit = FitOf(curve);
  EXPECT_TRUE(fit.at_zero[static_cast<std::size_t>(AllanTerm::kRateRandomWalk)]);
  EXPECT_TRUE(fit.at_zero[static_cast<std::size_t>(AllanTerm::kRateRamp)]);
  EXPECT_EQ(fit.coefficients.k_dps_per_sqrt_s, 0.0);
  EXPECT_EQ(fit.coefficients.r_dps_per_s, 0.0);
  EXPECT_GT(fit.coefficients.n_deg_per_sqrt_s, 0.0);
}

TEST(AllanFit, LeavesOutTermsSwitchedOff) {
  const AllanCoefficients truth{0.0, 1e-3, 5e-4, 2e-5, 0.0};
  AllanFitOptions options;
  options.fit_term = {false, true, true, true, false};
  const AllanFit fit = FitOf(ModelCurve(truth, 0.01, 1e5), options);
  EXPECT_EQ(fit.coefficients.q_deg, 0.0);
  EXPECT_EQ(fit.coefficients.r_dps_per_s, 0.0);
  EXPECT_TRUE(fit.at_zero[0]);
  EXPECT_TRUE(fit.at_zero[4]);
  EXPECT_NEAR(fit.coefficients.n_deg_per_sqrt_s / 1e-3, 1.0, 1e-6);
  EXPECT_NEAR(fit.coefficients.b_dps / 5e-4, 1.0, 1e-6);
  EXPECT_NEAR(fit.coefficients.k_dps_per_sqrt_s / 2e-5, 1.0, 1e-6);
}

TEST(AllanFit, RecoversAngleRandomWalkOfWhiteNoiseWithin5Percent) {
  constexpr double kN = 0.01;  // deg/sqrt(s) = 0.6 deg/sqrt(h)
  std::vector<double> rate(kSamples, 0.25);
  AddWhiteNoise(rate, kN, kFs, 101);
  const AllanCurve curve = CurveOf(rate, kFs);
  const AllanFit fit = FitOf(curve);
  EXPECT_NEAR(fit.coefficients.n_deg_per_sqrt_s / kN, 1.0, 0.05);
  // Wherever the curve is well determined (1000 clusters or more), the four other terms add
  // less to sigma^2 than three standard deviations of its estimate, 3 * 2 * relative_error.
  int checked = 0;
  for (const AllanPoint& p : curve.points) {
    if (p.independent_clusters < 1000) continue;
    AllanCoefficients others = fit.coefficients;
    others.n_deg_per_sqrt_s = 0.0;
    EXPECT_LT(model_allan_variance(others, p.tau_s), 6.0 * p.relative_error * kN * kN / p.tau_s)
        << p.tau_s;
    ++checked;
  }
  EXPECT_EQ(checked, 11);

  const SlopeMethodCoefficients slope = SlopeOf(curve);
  ASSERT_TRUE(slope.n_deg_per_sqrt_s.has_value());
  EXPECT_NEAR(*slope.n_deg_per_sqrt_s / kN, 1.0, 0.05);
  EXPECT_FALSE(slope.q_deg.has_value());
  EXPECT_FALSE(slope.b_dps.has_value());  // still falling at the longest tau: no minimum
  EXPECT_FALSE(slope.k_dps_per_sqrt_s.has_value());
  EXPECT_FALSE(slope.r_dps_per_s.has_value());
}

TEST(AllanFit, RecoversRateRandomWalkWithin15Percent) {
  constexpr double kK = 1e-3;  // deg/s/sqrt(s)
  constexpr double kN = 1e-3;  // crossing the random walk at tau = sqrt(3) N / K = 1.7 s
  std::vector<double> rate(kSamples, 0.0);
  AddRateRandomWalk(rate, kK, kFs, 202);
  AddWhiteNoise(rate, kN, kFs, 203);
  const AllanCurve curve = CurveOf(rate, kFs);
  const AllanFit fit = FitOf(curve);
  EXPECT_NEAR(fit.coefficients.k_dps_per_sqrt_s / kK, 1.0, 0.15);
  EXPECT_NEAR(fit.coefficients.n_deg_per_sqrt_s / kN, 1.0, 0.05);

  const SlopeMethodCoefficients slope = SlopeOf(curve);
  ASSERT_TRUE(slope.k_dps_per_sqrt_s.has_value());
  EXPECT_NEAR(*slope.k_dps_per_sqrt_s / kK, 1.0, 0.15);
  ASSERT_TRUE(slope.n_deg_per_sqrt_s.has_value());
  EXPECT_NEAR(*slope.n_deg_per_sqrt_s / kN, 1.0, 0.05);
  ASSERT_TRUE(slope.b_dps.has_value());  // the V between the two lines: an upper bound on B
  EXPECT_GT(*slope.b_dps, 0.0);
}

TEST(AllanFit, RecoversQuantisationWithin10Percent) {
  constexpr double kStep = 1e-3;  // deg, angle quantum q
  const double q_truth = kStep / std::sqrt(12.0);
  // White noise moving the angle by q/2 (one sigma) per sample keeps the quantisation error
  // white; on top of a constant 0.37 deg/s.
  const double n = 0.5 * kStep * std::sqrt(kFs);
  std::vector<double> rate(kSamples, 0.37);
  AddWhiteNoise(rate, n, kFs, 303);
  const AllanCurve curve = CurveOf(QuantiseAngle(rate, kStep, kFs), kFs);
  const AllanFit fit = FitOf(curve);
  EXPECT_NEAR(fit.coefficients.q_deg / q_truth, 1.0, 0.10);
  EXPECT_NEAR(fit.coefficients.n_deg_per_sqrt_s / n, 1.0, 0.05);
  // Without the Q term the same data give a clearly worse fit.
  AllanFitOptions no_q;
  no_q.fit_term[0] = false;
  EXPECT_GT(FitOf(curve, no_q).relative_rms_misfit, 5.0 * fit.relative_rms_misfit);
}

TEST(AllanFit, RecoversBiasInstabilityWithin30Percent) {
  constexpr double kFsSlow = 10.0;
  const Flicker flicker{1e-3, LogSpaced(1.0, 1e4, 2)};
  ASSERT_EQ(flicker.tc_s.size(), 9u);
  // The approximation is flat enough for a B to mean something: within 15 % over 3.5 decades.
  ASSERT_LT(flicker.Ripple(), 1.15);
  const double b_truth = flicker.B();
  EXPECT_NEAR(b_truth / flicker.sigma, 1.61, 0.01);
  std::vector<double> rate(std::size_t{1} << 19, 0.0);  // 14.6 h at 10 Hz
  flicker.AddTo(rate, kFsSlow, 404);
  AddWhiteNoise(rate, 1e-3, kFsSlow, 999);
  const AllanCurve curve = CurveOf(rate, kFsSlow);

  // The simulation follows the analytic curve it is calibrated by.
  for (const AllanPoint& p : curve.points) {
    if (p.independent_clusters < 100 || p.cluster_size < 10) continue;  // continuous-time formula
    const double analytic = std::sqrt(flicker.AllanVariance(p.tau_s) + 1e-6 / p.tau_s);
    EXPECT_NEAR(p.adev_dps / analytic, 1.0, 3.0 * p.relative_error) << p.tau_s;
  }
  const AllanFit fit = FitOf(curve);
  EXPECT_NEAR(fit.coefficients.b_dps / b_truth, 1.0, 0.30);
}

TEST(AllanFit, RecoversRateRampWithin5Percent) {
  constexpr double kR = 1e-5;  // deg/s^2: 0.1 deg/s more after 2.9 h
  std::vector<double> rate(kSamples, -0.5);
  for (std::size_t i = 0; i < rate.size(); ++i) rate[i] += kR * static_cast<double>(i) / kFs;
  AddWhiteNoise(rate, 1e-3, kFs, 505);
  const AllanCurve curve = CurveOf(rate, kFs);
  const AllanFit fit = FitOf(curve);
  EXPECT_NEAR(fit.coefficients.r_dps_per_s / kR, 1.0, 0.05);
  EXPECT_NEAR(fit.coefficients.n_deg_per_sqrt_s / 1e-3, 1.0, 0.05);
  const SlopeMethodCoefficients slope = SlopeOf(curve);
  ASSERT_TRUE(slope.r_dps_per_s.has_value());
  EXPECT_NEAR(*slope.r_dps_per_s / kR, 1.0, 0.10);
}

TEST(AllanFit, RecoversACombinedSeries) {
  // Typical MEMS figures: N = 0.06 deg/sqrt(h), B = 7 deg/h, K = 65 deg/h/sqrt(h), and the
  // angle read out in steps that white noise moves across by one step per sample.
  constexpr double kN = 1e-3;
  constexpr double kK = 3e-4;
  const double step = kN / std::sqrt(kFs);
  const double q_truth = step / std::sqrt(12.0);
  const Flicker flicker{2e-3 / 1.6, LogSpaced(0.1, 1e4, 2)};
  const double b_truth = flicker.B();
  std::vector<double> rate(kSamples, 0.1);
  flicker.AddTo(rate, kFs, 600);
  AddWhiteNoise(rate, kN, kFs, 650);
  AddRateRandomWalk(rate, kK, kFs, 651);
  const AllanCurve curve = CurveOf(QuantiseAngle(rate, step, kFs), kFs);

  const AllanFit fit = FitOf(curve);
  EXPECT_NEAR(fit.coefficients.n_deg_per_sqrt_s / kN, 1.0, 0.05);
  EXPECT_NEAR(fit.coefficients.b_dps / b_truth, 1.0, 0.30);
  EXPECT_NEAR(fit.coefficients.k_dps_per_sqrt_s / kK, 1.0, 0.30);
  EXPECT_NEAR(fit.coefficients.q_deg / q_truth, 1.0, 0.20);
  EXPECT_LT(fit.relative_rms_misfit, 0.05);

  const SlopeMethodCoefficients slope = SlopeOf(curve);
  ASSERT_TRUE(slope.n_deg_per_sqrt_s.has_value());
  EXPECT_NEAR(*slope.n_deg_per_sqrt_s / kN, 1.0, 0.15);
  ASSERT_TRUE(slope.b_dps.has_value());
  EXPECT_NEAR(*slope.b_dps / b_truth, 1.0, 0.30);
}

TEST(AllanFit, WeightsFollowTheClusterCounts) {
  // Two exact N curves, one pulled up 50 % at its last points. With few clusters there, the
  // fit barely moves; given many, it follows them.
  AllanCoefficients truth;
  truth.n_deg_per_sqrt_s = 1e-3;
  AllanCurve curve = ModelCurve(truth, 0.01, 100.0);
  AllanFitOptions n_only;
  n_only.fit_term = {false, true, false, false, false};
  for (std::size_t i = curve.points.size() - 5; i < curve.points.size(); ++i) {
    curve.points[i].adev_dps *= 1.5;
    curve.points[i].independent_clusters = 3;
  }
  const double few = FitOf(curve, n_only).coefficients.n_deg_per_sqrt_s;
  for (std::size_t i = curve.points.size() - 5; i < curve.points.size(); ++i) {
    curve.points[i].independent_clusters = 1'000'000;
  }
  const double many = FitOf(curve, n_only).coefficients.n_deg_per_sqrt_s;
  EXPECT_NEAR(few / 1e-3, 1.0, 1e-4);
  EXPECT_GT(many / 1e-3, 1.05);
}

TEST(AllanFit, RejectsWhatCannotBeFitted) {
  const AllanCurve empty;
  Expected<AllanFit> fit = fit_allan_coefficients(empty);
  ASSERT_FALSE(fit.ok());
  EXPECT_THAT(fit.error().message(), HasSubstr("curve: no point to fit: of 0 points"));

  AllanCoefficients truth;
  truth.n_deg_per_sqrt_s = 1e-3;
  const AllanCurve curve = ModelCurve(truth, 0.01, 1.0);
  AllanFitOptions options;
  options.fit_term = {false, false, false, false, false};
  fit = fit_allan_coefficients(curve, options);
  ASSERT_FALSE(fit.ok());
  EXPECT_EQ(fit.error().message(), "fit_term: no term to fit: every term is switched off");

  options = {};
  options.min_independent_clusters = 1;
  fit = fit_allan_coefficients(curve, options);
  ASSERT_FALSE(fit.ok());
  EXPECT_EQ(fit.error().message(), "min_independent_clusters: is 1; it must be >= 2");

  options = {};
  options.min_independent_clusters = 2'000'000;
  fit = fit_allan_coefficients(curve, options);
  ASSERT_FALSE(fit.ok());
  EXPECT_THAT(fit.error().message(), HasSubstr("none has sigma^2 > 0 and at least 2000000"));
}

// ---- (b) The slope method ----------------------------------------------------------------------

TEST(AllanSlopeMethod, ReadsEachTermOffAnExactCurve) {
  // Crossovers at least three decades apart: Q|N at 0.03 s, N|B at 10 s, B|K at 10^4 s, K|R at
  // 10^7 s.
  AllanCoefficients truth;
  truth.q_deg = 1e-4;
  truth.n_deg_per_sqrt_s = 1e-3;
  truth.b_dps = std::sqrt(1e-7 / (2.0 * std::numbers::ln2 / std::numbers::pi));
  truth.k_dps_per_sqrt_s = std::sqrt(3e-11);
  truth.r_dps_per_s = std::sqrt(2e-18);
  const SlopeMethodCoefficients slope = SlopeOf(ModelCurve(truth, 1e-5, 1e10));
  for (AllanTerm term : kAllanTerms) {
    ASSERT_TRUE(slope[term].has_value()) << term_name(term);
    EXPECT_NEAR(*slope[term] / truth[term], 1.0, 0.10) << term_name(term);
  }
  // The minimum lies above the floor by the N and K terms there: B reads high.
  EXPECT_GT(*slope.b_dps, truth.b_dps);
}

TEST(AllanSlopeMethod, ReportsNotFoundWithoutARegionOfTheSlope) {
  AllanCoefficients truth;
  truth.k_dps_per_sqrt_s = 1e-4;  // a single +1/2 line
  const SlopeMethodCoefficients slope = SlopeOf(ModelCurve(truth, 0.01, 1000.0));
  ASSERT_TRUE(slope.k_dps_per_sqrt_s.has_value());
  EXPECT_NEAR(*slope.k_dps_per_sqrt_s / 1e-4, 1.0, 1e-9);
  EXPECT_FALSE(slope.q_deg.has_value());
  EXPECT_FALSE(slope.n_deg_per_sqrt_s.has_value());
  EXPECT_FALSE(slope.b_dps.has_value());  // the minimum is the first point
  EXPECT_FALSE(slope.r_dps_per_s.has_value());
}

TEST(AllanSlopeMethod, RejectsBadInput) {
  AllanCoefficients truth;
  truth.n_deg_per_sqrt_s = 1e-3;
  SlopeMethodOptions options;
  options.slope_tolerance = 0.0;
  Expected<SlopeMethodCoefficients> slope =
      read_slope_method_coefficients(ModelCurve(truth, 0.01, 1.0), options);
  ASSERT_FALSE(slope.ok());
  EXPECT_THAT(slope.error().message(), HasSubstr("slope_tolerance: is 0"));

  options = {};
  options.min_region_points = 1;
  slope = read_slope_method_coefficients(ModelCurve(truth, 0.01, 1.0), options);
  ASSERT_FALSE(slope.ok());
  EXPECT_EQ(slope.error().message(), "min_region_points: is 1; it must be >= 2");

  slope = read_slope_method_coefficients(ModelCurve(truth, 0.01, 0.02));  // 4 points
  EXPECT_TRUE(slope.ok());
  slope = read_slope_method_coefficients(ModelCurve(truth, 0.01, 0.015));  // 2 points
  ASSERT_FALSE(slope.ok());
  EXPECT_THAT(slope.error().message(), HasSubstr("needs at least 3 points"));
  EXPECT_THAT(slope.error().message(), HasSubstr("the curve has 2"));
}

}  // namespace
}  // namespace gyrogate::calib
