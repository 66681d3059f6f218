#include "calib/baselines/wavelet_denoise.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstddef>
#include <cstdio>
#include <limits>
#include <random>
#include <vector>

namespace gyrogate::calib {
namespace {

std::vector<double> noisy_constant(std::size_t n, double value, double sigma, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> noise(0.0, sigma);
  std::vector<double> x(n);
  for (double& v : x) v = value + noise(rng);
  return x;
}

double mse(const std::vector<double>& a, double value) {
  double s = 0.0;
  for (double v : a) s += (v - value) * (v - value);
  return s / static_cast<double>(a.size());
}

double max_abs_diff(const std::vector<double>& a, const std::vector<double>& b) {
  double m = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) m = std::max(m, std::abs(a[i] - b[i]));
  return m;
}

TEST(WaveletDenoise, MaxLevelAndPowerOfTwoHelpers) {
  EXPECT_EQ(max_decomposition_level(20000, 8), 11);  // 20000 / 7 = 2857 -> 2^11 = 2048
  EXPECT_EQ(max_decomposition_level(2201, 8), 8);    // 314 -> 256
  EXPECT_EQ(max_decomposition_level(14, 8), 1);
  EXPECT_EQ(max_decomposition_level(13, 8), 0);
  EXPECT_EQ(max_decomposition_level(64, 4), 4);  // 3 * 16 = 48 <= 64 < 96
  EXPECT_EQ(next_power_of_two(1), 1u);
  EXPECT_EQ(next_power_of_two(1024), 1024u);
  EXPECT_EQ(next_power_of_two(1025), 2048u);
  EXPECT_EQ(next_power_of_two(20000), 32768u);
}

// With a zero threshold the whole procedure (pad, forward, threshold, inverse, trim) is an
// identity up to rounding, for power-of-two and other lengths, for every supported member.
TEST(WaveletDenoise, ZeroThresholdReconstructsInput) {
  for (std::size_t n : {16u, 1000u, 1024u, 2201u, 4096u, 20000u}) {
    std::vector<double> x = noisy_constant(n, -20.0, 0.5, 11u + static_cast<unsigned>(n));
    for (int k : {4, 8, 20}) {
      if (max_decomposition_level(n, k) < 1) continue;
      WaveletOptions opt;
      opt.daubechies_k = k;
      opt.level = max_decomposition_level(n, k);
      opt.rule = ThresholdRule::kFixed;
      opt.fixed_threshold_dps = 0.0;
      for (ThresholdMode mode : {ThresholdMode::kSoft, ThresholdMode::kHard}) {
        opt.mode = mode;
        auto out = wavelet_denoise(x, opt);
        ASSERT_TRUE(out.ok()) << out.error().message();
        ASSERT_EQ(out.value().signal_dps.size(), n);
        EXPECT_LT(max_abs_diff(out.value().signal_dps, x), 1e-12) << "n=" << n << " k=" << k;
        EXPECT_EQ(out.value().padded_length, next_power_of_two(n));
      }
    }
  }
}

TEST(WaveletDenoise, TransformRoundTripAndOrthogonality) {
  auto t = WaveletTransform::create(8, 256);
  ASSERT_TRUE(t.ok()) << t.error().message();
  std::vector<double> x = noisy_constant(256, 3.0, 1.0, 5);
  std::vector<double> c = x;
  ASSERT_TRUE(t.value().forward(c).ok());
  double ex = 0.0, ec = 0.0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    ex += x[i] * x[i];
    ec += c[i] * c[i];
  }
  EXPECT_NEAR(ec / ex, 1.0, 1e-12);  // orthonormal transform keeps the energy
  ASSERT_TRUE(t.value().inverse(c).ok());
  EXPECT_LT(max_abs_diff(c, x), 1e-12);

  // A move keeps the handles working.
  WaveletTransform moved = std::move(t).value();
  std::vector<double> y = x;
  ASSERT_TRUE(moved.forward(y).ok());
  ASSERT_TRUE(moved.inverse(y).ok());
  EXPECT_LT(max_abs_diff(y, x), 1e-12);

  std::vector<double> wrong(128, 0.0);
  EXPECT_FALSE(moved.forward(wrong).ok());
}

// White noise at level L: the universal threshold removes (nearly) every detail coefficient of
// scales 1..L, leaving the level-L approximation, which keeps 1/2^L of the noise energy.
TEST(WaveletDenoise, NoisyConstantMseFallsByTwoToTheLevel) {
  const double value = -1.0;
  const double sigma = 0.05;
  const std::vector<double> x = noisy_constant(20000, value, sigma, 42);
  for (int level : {5, 8}) {
    WaveletOptions opt;
    opt.level = level;
    auto out = wavelet_denoise(x, opt);
    ASSERT_TRUE(out.ok()) << out.error().message();
    // The MAD estimate from ~10^4 coefficients has a relative spread of ~1.2 %.
    EXPECT_NEAR(out.value().sigma_dps, sigma, 0.05 * sigma);
    EXPECT_NEAR(out.value().threshold_dps,
                out.value().sigma_dps * std::sqrt(2.0 * std::log(20000.0)), 1e-15);
    const double factor = mse(x, value) / mse(out.value().signal_dps, value);
    const double expected = std::pow(2.0, level);
    std::printf("level %d: MSE factor %.2f (2^L = %.0f)\n", level, factor, expected);
    // The filtered MSE is the energy of ~n/2^L approximation coefficients: relative spread
    // sqrt(2 * 2^L / n). Allow four times that.
    const double spread = 4.0 * std::sqrt(2.0 * expected / 20000.0);
    EXPECT_GT(factor, expected / (1.0 + spread)) << "level " << level;
    EXPECT_LT(factor, expected / (1.0 - spread)) << "level " << level;
  }
}

TEST(WaveletDenoise, AutomaticLevelIsFiveWhenTheLengthAllows) {
  const std::vector<double> x = noisy_constant(2201, -20.0, 0.1, 3);
  auto out = wavelet_denoise(x);
  ASSERT_TRUE(out.ok()) << out.error().message();
  EXPECT_EQ(out.value().level, 5);
  EXPECT_EQ(out.value().daubechies_k, 8);
  EXPECT_EQ(out.value().mode, ThresholdMode::kSoft);
  EXPECT_EQ(out.value().rule, ThresholdRule::kUniversal);

  const std::vector<double> short_x = noisy_constant(50, 0.0, 0.1, 3);  // 50 / 7 -> level 2
  auto short_out = wavelet_denoise(short_x);
  ASSERT_TRUE(short_out.ok()) << short_out.error().message();
  EXPECT_EQ(short_out.value().level, 2);
}

// A rate step (0 -> 10 deg/s) survives: the denoised series is within a few noise sigmas of the
// step away from it, and the jump is still sharp.
TEST(WaveletDenoise, StepStaysAStep) {
  const std::size_t n = 3000;
  const std::size_t edge = 1500;
  const double sigma = 0.05;
  std::vector<double> truth(n);
  for (std::size_t i = 0; i < n; ++i) truth[i] = i < edge ? 0.0 : 10.0;
  std::vector<double> x = noisy_constant(n, 0.0, sigma, 7);
  for (std::size_t i = 0; i < n; ++i) x[i] += truth[i];

  auto out = wavelet_denoise(x);
  ASSERT_TRUE(out.ok()) << out.error().message();
  const std::vector<double>& y = out.value().signal_dps;
  const std::size_t guard = 64;  // samples either side of the step
  double max_err_away = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    if (i + guard >= edge && i < edge + guard) continue;
    max_err_away = std::max(max_err_away, std::abs(y[i] - truth[i]));
  }
  std::printf("max error away from the step %.4f; y[edge-4..edge+3] =", max_err_away);
  for (std::size_t i = edge - 4; i < edge + 4; ++i) std::printf(" %.3f", y[i]);
  std::printf("\n");
  EXPECT_LT(max_err_away, 3.0 * sigma);
  // Sharp: from below 10 % to above 90 % of the jump between two neighbouring samples.
  EXPECT_LT(y[edge - 1], 1.0);
  EXPECT_GT(y[edge], 9.0);
  // Flat on either side: means over 200 samples, 64 away from the step.
  double before = 0.0, after = 0.0;
  for (std::size_t i = 0; i < 200; ++i) {
    before += y[edge - guard - 200 + i] / 200.0;
    after += y[edge + guard + i] / 200.0;
  }
  EXPECT_NEAR(before, 0.0, 0.02);
  EXPECT_NEAR(after, 10.0, 0.02);
}

TEST(WaveletDenoise, SoftAndHardThresholdByHand) {
  const double t = 1.0;
  const std::vector<double> in = {-3.0, -1.0, -0.5, 0.0, 0.5, 1.0, 1.25, 2.5};
  const std::vector<double> soft = {-2.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.25, 1.5};
  const std::vector<double> hard = {-3.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.25, 2.5};
  for (std::size_t i = 0; i < in.size(); ++i) {
    EXPECT_DOUBLE_EQ(soft_threshold(in[i], t), soft[i]) << in[i];
    EXPECT_DOUBLE_EQ(hard_threshold(in[i], t), hard[i]) << in[i];
  }
}

// End to end on known coefficients: synthesise a series from a coefficient vector, denoise
// with a fixed threshold at level 2, transform back, and find exactly the thresholded
// coefficients on scales 1-2 ([16, 64) for 64 samples) and the others untouched.
TEST(WaveletDenoise, ThresholdsOnlyTheChosenScales) {
  const std::size_t n = 64;
  const double t = 0.6;
  std::vector<double> coeff(n);
  for (std::size_t i = 0; i < n; ++i) {
    coeff[i] = (i % 2 == 0 ? 1.0 : -1.0) * 0.25 * static_cast<double>(i % 7);
  }
  auto transform = WaveletTransform::create(4, n);
  ASSERT_TRUE(transform.ok()) << transform.error().message();
  std::vector<double> x = coeff;
  ASSERT_TRUE(transform.value().inverse(x).ok());

  for (ThresholdMode mode : {ThresholdMode::kSoft, ThresholdMode::kHard}) {
    WaveletOptions opt;
    opt.daubechies_k = 4;
    opt.level = 2;
    opt.rule = ThresholdRule::kFixed;
    opt.fixed_threshold_dps = t;
    opt.mode = mode;
    auto out = wavelet_denoise(x, opt);
    ASSERT_TRUE(out.ok()) << out.error().message();
    std::vector<double> got = out.value().signal_dps;
    ASSERT_TRUE(transform.value().forward(got).ok());
    std::size_t zeroed = 0;
    for (std::size_t i = 0; i < n; ++i) {
      double want = coeff[i];
      if (i >= 16) {
        want = mode == ThresholdMode::kSoft ? soft_threshold(coeff[i], t)
                                            : hard_threshold(coeff[i], t);
        if (std::abs(coeff[i]) <= t) ++zeroed;
      }
      EXPECT_NEAR(got[i], want, 1e-12) << "coefficient " << i << " mode " << to_string(mode);
    }
    // |c| in {0, 0.25, 0.5} on scales 1-2 fall to zero: i % 7 in {0, 1, 2}.
    EXPECT_EQ(out.value().coefficients_thresholded, zeroed);
    EXPECT_GT(zeroed, 10u);
  }
}

TEST(WaveletDenoise, Errors) {
  const std::vector<double> good = noisy_constant(100, 0.0, 0.1, 1);
  auto expect_error = [](const Expected<WaveletDenoised>& r, const std::string& where) {
    ASSERT_FALSE(r.ok());
    EXPECT_EQ(r.error().where, where) << r.error().message();
  };
  expect_error(wavelet_denoise(std::vector<double>{}), "input");

  std::vector<double> with_nan = good;
  with_nan[17] = std::numeric_limits<double>::quiet_NaN();
  expect_error(wavelet_denoise(with_nan), "input[17]");
  std::vector<double> with_inf = good;
  with_inf[99] = -std::numeric_limits<double>::infinity();
  expect_error(wavelet_denoise(with_inf), "input[99]");

  for (int k : {-2, 0, 2, 3, 5, 21, 22}) {
    WaveletOptions opt;
    opt.daubechies_k = k;
    expect_error(wavelet_denoise(good, opt), "options.daubechies_k");
  }
  WaveletOptions deep;
  deep.level = 4;  // 100 / 7 -> at most 3
  expect_error(wavelet_denoise(good, deep), "options.level");
  deep.level = 3;
  EXPECT_TRUE(wavelet_denoise(good, deep).ok());
  deep.level = -1;
  expect_error(wavelet_denoise(good, deep), "options.level");
  expect_error(wavelet_denoise(std::vector<double>(13, 1.0)), "options.level");  // too short

  WaveletOptions fixed;
  fixed.rule = ThresholdRule::kFixed;
  fixed.fixed_threshold_dps = -0.1;
  expect_error(wavelet_denoise(good, fixed), "options.fixed_threshold_dps");
  fixed.fixed_threshold_dps = std::numeric_limits<double>::quiet_NaN();
  expect_error(wavelet_denoise(good, fixed), "options.fixed_threshold_dps");

  auto bad_len = WaveletTransform::create(8, 100);
  ASSERT_FALSE(bad_len.ok());
  EXPECT_EQ(bad_len.error().where, "length");
  auto bad_k = WaveletTransform::create(7, 128);
  ASSERT_FALSE(bad_k.ok());
  EXPECT_EQ(bad_k.error().where, "daubechies_k");
}

}  // namespace
}  // namespace gyrogate::calib
