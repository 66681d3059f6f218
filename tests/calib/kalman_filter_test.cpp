#include "calib/baselines/kalman_filter.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstddef>
#include <limits>
#include <random>
#include <string>
#include <vector>

namespace gyrogate::calib {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

KalmanNoise noise_of(double q, double r) {
  auto n = make_kalman_noise(q, r);
  EXPECT_TRUE(n.ok()) << n.error().message();
  return n.value();
}

double mse_from(const std::vector<double>& a, const std::vector<double>& b, std::size_t skip) {
  double s = 0.0;
  for (std::size_t i = skip; i < a.size(); ++i) s += (a[i] - b[i]) * (a[i] - b[i]);
  return s / static_cast<double>(a.size() - skip);
}

// A random-walk rate x (variance q per sample) and its measurement z = x + N(0, r).
struct Simulated {
  std::vector<double> truth;
  std::vector<double> measured;
};
Simulated simulate(std::size_t n, double x0, double q, double r, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> unit(0.0, 1.0);
  Simulated s;
  double x = x0;
  for (std::size_t i = 0; i < n; ++i) {
    if (i > 0) x += std::sqrt(q) * unit(rng);
    s.truth.push_back(x);
    s.measured.push_back(x + std::sqrt(r) * unit(rng));
  }
  return s;
}

TEST(KalmanFilter, GainConvergesToTheClosedFormSteadyState) {
  struct Case {
    double q, r;
  };
  for (const Case& c : {Case{1e-2, 1.0}, Case{1e-4, 0.2}, Case{3.0, 0.5}, Case{5e-10, 0.2}}) {
    const KalmanNoise noise = noise_of(c.q, c.r);
    auto ss = kalman_steady_state(noise);
    ASSERT_TRUE(ss.ok()) << ss.error().message();
    const KalmanSteadyState& s = ss.value();

    // The closed form satisfies the Riccati equation.
    const double p_post = s.p_prior_dps2 * c.r / (s.p_prior_dps2 + c.r);
    EXPECT_NEAR(p_post + c.q, s.p_prior_dps2, 1e-12 * s.p_prior_dps2);
    EXPECT_NEAR(s.p_post_dps2, p_post, 1e-12 * p_post);
    EXPECT_NEAR(s.gain, s.p_prior_dps2 / (s.p_prior_dps2 + c.r), 1e-15);

    // The filter's gain after many steps (the gain does not depend on the measurements).
    auto filter = ScalarKalmanFilter::create(noise);
    ASSERT_TRUE(filter.ok());
    for (int i = 0; i < 1'000'000; ++i) filter.value().update(0.25);
    EXPECT_NEAR(filter.value().last_gain(), s.gain, 1e-12 * s.gain) << "q=" << c.q;
    EXPECT_NEAR(filter.value().variance_dps2(), s.p_post_dps2, 1e-12 * s.p_post_dps2);
  }
}

TEST(KalmanFilter, ZeroProcessNoiseHasZeroSteadyGain) {
  auto ss = kalman_steady_state(noise_of(0.0, 1.0));
  ASSERT_TRUE(ss.ok());
  EXPECT_EQ(ss.value().gain, 0.0);
  EXPECT_EQ(ss.value().p_prior_dps2, 0.0);
  // With q = 0 the filter is the running mean.
  auto f = ScalarKalmanFilter::create(noise_of(0.0, 1.0));
  ASSERT_TRUE(f.ok());
  EXPECT_DOUBLE_EQ(f.value().update(1.0), 1.0);
  EXPECT_DOUBLE_EQ(f.value().update(2.0), 1.5);
  EXPECT_DOUBLE_EQ(f.value().update(6.0), 3.0);
  EXPECT_DOUBLE_EQ(f.value().variance_dps2(), 1.0 / 3.0);
}

// A constant rate plus white noise: the steady filter is an exponential smoother whose error
// variance is K r / (2 - K), so the MSE falls by (2 - K) / K.
TEST(KalmanFilter, NoisyConstantMseFallsByThePredictedFactor) {
  const double r = 0.01;
  const KalmanNoise noise = noise_of(1e-3 * r, r);
  const Simulated sim = simulate(200'000, -20.0, 0.0, r, 2024);
  auto y = kalman_filter_series(sim.measured, noise);
  ASSERT_TRUE(y.ok()) << y.error().message();
  const auto ss = kalman_steady_state(noise).value();
  const std::size_t burn_in = 2000;  // > 60 time constants 1/K
  const double measured =
      mse_from(sim.measured, sim.truth, burn_in) / mse_from(y.value(), sim.truth, burn_in);
  const double predicted = r / ss.constant_rate_error_variance_dps2;
  EXPECT_NEAR(measured / predicted, 1.0, 0.10) << measured << " vs " << predicted;
  EXPECT_NEAR(predicted, (2.0 - ss.gain) / ss.gain, 1e-9 * predicted);
}

// When the rate does follow the modelled random walk, the filtered error variance is P = K r.
TEST(KalmanFilter, RandomWalkRateErrorMatchesPosteriorVariance) {
  const double r = 0.04;
  const double q = 1e-2 * r;
  const KalmanNoise noise = noise_of(q, r);
  const Simulated sim = simulate(200'000, 1.0, q, r, 99);
  auto y = kalman_filter_series(sim.measured, noise);
  ASSERT_TRUE(y.ok());
  const auto ss = kalman_steady_state(noise).value();
  const double filtered = mse_from(y.value(), sim.truth, 1000);
  EXPECT_NEAR(filtered / ss.p_post_dps2, 1.0, 0.10);
  EXPECT_NEAR(mse_from(sim.measured, sim.truth, 1000) / r, 1.0, 0.05);
}

TEST(KalmanFilter, TunedProcessNoiseBeatsHundredfoldLargerAndSmaller) {
  const double r = 0.01;
  const double q_true = 1e-4 * r;
  const Simulated train = simulate(5000, -1.0, q_true, r, 7);
  const Simulated test = simulate(20000, -1.0, q_true, r, 8);
  auto tuned = tune_kalman(train.measured, train.truth);
  ASSERT_TRUE(tuned.ok()) << tuned.error().message();
  const KalmanTuning& t = tuned.value();
  EXPECT_EQ(t.noise.source, KalmanNoiseSource::kTrained);
  EXPECT_NEAR(t.noise.r_dps2 / r, 1.0, 0.05);  // residual variance of 5000 samples
  EXPECT_FALSE(t.at_lower_bound);
  EXPECT_GT(t.noise.q_dps2, q_true / 4.0);
  EXPECT_LT(t.noise.q_dps2, q_true * 4.0);
  EXPECT_LT(t.training_mse_dps2, t.raw_mse_dps2);

  auto mse_with = [](const Simulated& s, double q, double rr) {
    auto y = kalman_filter_series(s.measured, make_kalman_noise(q, rr).value());
    return mse_from(y.value(), s.truth, 0);
  };
  const double q = t.noise.q_dps2;
  const double rr = t.noise.r_dps2;
  // The tuning score has the (here tiny) mean error removed: at most the plain MSE.
  EXPECT_LE(t.training_mse_dps2, mse_with(train, q, rr));
  EXPECT_NEAR(mse_with(train, q, rr), t.training_mse_dps2, 0.02 * t.training_mse_dps2);
  for (const Simulated* s : {&train, &test}) {
    const double best = mse_with(*s, q, rr);
    EXPECT_LT(best, mse_with(*s, 100.0 * q, rr));
    EXPECT_LT(best, mse_with(*s, q / 100.0, rr));
  }
}

// On a constant rate, smaller q only averages longer: the tuned q is tiny.
TEST(KalmanFilter, TuningOnAConstantRateFindsATinyProcessNoise) {
  const double r = 0.01;
  const Simulated train = simulate(2000, -20.0, 0.0, r, 5);
  auto tuned = tune_kalman(train.measured, train.truth);
  ASSERT_TRUE(tuned.ok()) << tuned.error().message();
  EXPECT_LT(tuned.value().noise.q_dps2 / tuned.value().noise.r_dps2, 1e-5);
  EXPECT_LT(tuned.value().training_mse_dps2, 0.05 * tuned.value().raw_mse_dps2);
}

TEST(KalmanFilter, TuningOverIndependentRecordingsRestartsTheFilterAtEach) {
  // Two constant-rate recordings, concatenated: a filter run straight through must follow a
  // 20 deg/s jump and wants a large q; restarted at each recording, a tiny q is best.
  const double r = 0.01;
  Simulated a = simulate(1000, -20.0, 0.0, r, 7);
  const Simulated b = simulate(1000, 0.0, 0.0, r, 8);
  a.truth.insert(a.truth.end(), b.truth.begin(), b.truth.end());
  a.measured.insert(a.measured.end(), b.measured.begin(), b.measured.end());
  const KalmanTuning straight = tune_kalman(a.measured, a.truth).value();
  KalmanTuningOptions o;
  o.segment_starts = {1000};
  const KalmanTuning restarted = tune_kalman(a.measured, a.truth, o).value();
  EXPECT_LT(restarted.noise.q_dps2 / restarted.noise.r_dps2, 1e-4);
  EXPECT_GT(straight.noise.q_dps2, 30.0 * restarted.noise.q_dps2);
  EXPECT_NEAR(restarted.noise.r_dps2, r, 0.1 * r);
  o.segment_starts = {2000};
  EXPECT_EQ(tune_kalman(a.measured, a.truth, o).error().where, "options.segment_starts");
}

TEST(KalmanFilter, NoiseFromAllanCoefficients) {
  // N = 0.01 deg/s/sqrt(Hz), K = 1e-3 deg/s/sqrt(s), 2 kHz.
  auto n = noise_from_allan(0.01, 1e-3, 2000.0);
  ASSERT_TRUE(n.ok()) << n.error().message();
  EXPECT_EQ(n.value().source, KalmanNoiseSource::kAllan);
  EXPECT_NEAR(n.value().r_dps2, 0.2, 1e-15);
  EXPECT_NEAR(n.value().q_dps2, 5e-10, 1e-24);
  // No rate random walk: the floor keeps q > 0.
  auto floor = noise_from_allan(0.01, 0.0, 2000.0, 1e-9);
  ASSERT_TRUE(floor.ok());
  EXPECT_NEAR(floor.value().q_dps2, 0.2e-9, 1e-24);
  auto default_floor = noise_from_allan(0.01, 0.0, 2000.0);
  ASSERT_TRUE(default_floor.ok());
  EXPECT_GT(default_floor.value().q_dps2, 0.0);
}

TEST(KalmanFilter, MissingMeasurementPredictsOnly) {
  auto f = ScalarKalmanFilter::create(noise_of(0.5, 1.0), 2.0, 1.0);
  ASSERT_TRUE(f.ok());
  EXPECT_DOUBLE_EQ(f.value().update(kNaN), 2.0);
  EXPECT_DOUBLE_EQ(f.value().variance_dps2(), 1.5);
  EXPECT_EQ(f.value().last_gain(), 0.0);
  // P- = 2.0, K = 2/3.
  EXPECT_DOUBLE_EQ(f.value().update(5.0), 2.0 + (2.0 / 3.0) * 3.0);

  auto fresh = ScalarKalmanFilter::create(noise_of(0.5, 1.0));
  ASSERT_TRUE(fresh.ok());
  EXPECT_TRUE(std::isnan(fresh.value().update(kNaN)));
  EXPECT_FALSE(fresh.value().initialised());
  EXPECT_DOUBLE_EQ(fresh.value().update(3.0), 3.0);
  EXPECT_EQ(fresh.value().last_gain(), 1.0);
}

TEST(KalmanFilter, BadParametersAreErrorsNamingTheParameter) {
  auto where = [](const auto& result) {
    EXPECT_FALSE(result.ok());
    return result.ok() ? std::string("<ok>") : result.error().where;
  };
  EXPECT_EQ(where(make_kalman_noise(-1e-9, 1.0)), "q_dps2");
  EXPECT_EQ(where(make_kalman_noise(kNaN, 1.0)), "q_dps2");
  EXPECT_EQ(where(make_kalman_noise(std::numeric_limits<double>::infinity(), 1.0)), "q_dps2");
  EXPECT_EQ(where(make_kalman_noise(1e-3, 0.0)), "r_dps2");
  EXPECT_EQ(where(make_kalman_noise(1e-3, -1.0)), "r_dps2");
  EXPECT_EQ(where(make_kalman_noise(1e-3, kNaN)), "r_dps2");

  const KalmanNoise bad_q{-1.0, 1.0, KalmanNoiseSource::kGiven};
  const KalmanNoise bad_r{1.0, 0.0, KalmanNoiseSource::kGiven};
  EXPECT_EQ(where(kalman_steady_state(bad_q)), "q_dps2");
  EXPECT_EQ(where(kalman_steady_state(bad_r)), "r_dps2");
  EXPECT_EQ(where(ScalarKalmanFilter::create(bad_q)), "q_dps2");
  EXPECT_EQ(where(ScalarKalmanFilter::create(bad_r, 0.0, 1.0)), "r_dps2");
  EXPECT_EQ(where(ScalarKalmanFilter::create(noise_of(1e-3, 1.0), kNaN, 1.0)), "x0_dps");
  EXPECT_EQ(where(ScalarKalmanFilter::create(noise_of(1e-3, 1.0), 0.0, -1.0)), "p0_dps2");
  EXPECT_EQ(where(ScalarKalmanFilter::create(noise_of(1e-3, 1.0), 0.0, kNaN)), "p0_dps2");

  EXPECT_EQ(where(noise_from_allan(0.0, 1e-3, 2000.0)), "angle_random_walk_dps_per_sqrt_hz");
  EXPECT_EQ(where(noise_from_allan(kNaN, 1e-3, 2000.0)), "angle_random_walk_dps_per_sqrt_hz");
  EXPECT_EQ(where(noise_from_allan(0.01, -1e-3, 2000.0)), "rate_random_walk_dps_per_sqrt_s");
  EXPECT_EQ(where(noise_from_allan(0.01, 1e-3, 0.0)), "sample_rate_hz");
  EXPECT_EQ(where(noise_from_allan(0.01, 1e-3, 2000.0, 0.0)), "min_q_over_r");

  const std::vector<double> z = {1.0, kNaN, 2.0};
  EXPECT_EQ(where(kalman_filter_series(z, noise_of(1e-3, 1.0))), "z[1]");
  EXPECT_EQ(where(kalman_filter_series(std::vector<double>{}, noise_of(1e-3, 1.0))), "z");
  EXPECT_EQ(where(kalman_filter_series(std::vector<double>{1.0}, bad_r)), "r_dps2");

  const std::vector<double> raw = {1.0, 1.1, 0.9, 1.05};
  const std::vector<double> ref = {1.0, 1.0, 1.0, 1.0};
  EXPECT_EQ(where(tune_kalman(raw, std::vector<double>{1.0, 1.0})), "reference");
  EXPECT_EQ(where(tune_kalman(std::vector<double>{1.0, 2.0}, std::vector<double>{1.0, 2.0})),
            "raw");
  EXPECT_EQ(where(tune_kalman(ref, ref)), "raw");  // zero residual variance
  EXPECT_EQ(where(tune_kalman(raw, std::vector<double>{1.0, 1.0, kNaN, 1.0})), "reference[2]");
  KalmanTuningOptions bad_opt;
  bad_opt.grid_step_log10 = 0.0;
  EXPECT_EQ(where(tune_kalman(raw, ref, bad_opt)), "options.grid_step_log10");
  EXPECT_TRUE(tune_kalman(raw, ref).ok());
}

}  // namespace
}  // namespace gyrogate::calib
