#include "model/training/lead_filter_fit.hpp"

#include <cmath>
#include <numbers>
#include <vector>

#include <gtest/gtest.h>

#include "tests/model/test_data.hpp"

namespace gyrogate::model {
namespace {

constexpr double kSampleRateHz = 2000.0;

// A sensor with a first-order lag of `lag_samples` (time constant, in samples) on one axis:
// raw = low-pass(desired) + white noise of std noise_dps. The desired rate is a chirp 0.5 -> 40 Hz
// of 20 deg/s over `samples`, or a sine of 20 deg/s at sine_hz.
struct OneAxis {
  std::vector<double> raw, desired;

  OneAxis(int samples, double lag_samples, double noise_dps, std::uint64_t seed,
          double sine_hz = 0.0) {
    testing::Gaussian g(seed);
    const double alpha = std::exp(-1.0 / lag_samples);
    const double duration_s = samples / kSampleRateHz;
    double state = 0.0;
    for (int n = 0; n < samples; ++n) {
      const double t = n / kSampleRateHz;
      const double phase =
          sine_hz > 0.0 ? sine_hz * t : 0.5 * t + 0.5 * (40.0 - 0.5) / duration_s * t * t;
      const double u = 20.0 * std::sin(2.0 * std::numbers::pi * phase);
      state = n == 0 ? u : alpha * state + (1.0 - alpha) * u;
      desired.push_back(u);
      raw.push_back(state + noise_dps * g());
    }
  }

  LeadFitSeries series() const {
    LeadFitSeries s;
    s.raw_dps[0] = raw;
    s.desired_dps[0] = desired;
    s.end = raw.size();
    return s;
  }
};

double mse(const std::vector<double>& a, const std::vector<double>& b, std::size_t from) {
  double sq = 0.0;
  for (std::size_t i = from; i < a.size(); ++i) sq += (a[i] - b[i]) * (a[i] - b[i]);
  return sq / static_cast<double>(a.size() - from);
}

// The filter's output over a recording, as GyroCompensator runs it (taps repeat row 0 at first).
std::vector<double> filtered(const LeadFilter& f, const std::vector<double>& raw) {
  std::vector<double> out;
  std::vector<std::array<double, 3>> history(static_cast<std::size_t>(f.taps));
  for (std::size_t n = 0; n < raw.size(); ++n) {
    for (std::size_t k = 0; k < history.size(); ++k) {
      history[k] = {raw[n >= k ? n - k : 0], 0.0, 0.0};
    }
    out.push_back(f.apply(history)[0]);
  }
  return out;
}

LeadFitOptions one_axis(double max_noise_gain) {
  LeadFitOptions o;
  o.axes = 1;
  o.max_noise_gain = max_noise_gain;
  return o;
}

TEST(LeadFilterFit, UndoesAKnownLagOnARecordingItDidNotSee) {
  const double noise = 0.05;
  const OneAxis training(40'000, 2.0, noise, 1);
  const std::vector<LeadFitSeries> series = {training.series()};
  auto fit = fit_lead_filter(series, one_axis(1.0));
  ASSERT_TRUE(fit.ok()) << fit.error().message();
  const LeadFitResult& r = fit.value();
  EXPECT_TRUE(r.kept[0]);
  EXPECT_FALSE(r.filter.is_identity());
  EXPECT_LT(r.blocked_mse_filter_dps2[0], 0.05 * r.blocked_mse_identity_dps2[0]);
  EXPECT_LE(r.noise_gain[0], 1.0 + 1e-9);
  double sum = 0.0, gain = 0.0;
  for (int k = 0; k < r.filter.taps; ++k) {
    sum += r.filter.coefficients[0][static_cast<std::size_t>(k)];
    gain += std::pow(r.filter.coefficients[0][static_cast<std::size_t>(k)], 2);
  }
  EXPECT_NEAR(sum, 1.0, 1e-12);
  EXPECT_NEAR(gain, r.noise_gain[0], 1e-12);
  ASSERT_TRUE(r.filter.validate().ok());

  // Held out: a 7 Hz sine of another seed. Raw is off by the lag (MSE about 0.23 (deg/s)^2); the
  // filter lands near the noise (variance 0.0025), which a memoryless correction cannot beat.
  const OneAxis held(8'000, 2.0, noise, 2, 7.0);
  const double raw_mse = mse(held.raw, held.desired, 100);
  const double filtered_mse = mse(filtered(r.filter, held.raw), held.desired, 100);
  EXPECT_GT(raw_mse, 0.1);
  EXPECT_LT(filtered_mse, 1.6 * noise * noise) << "raw " << raw_mse;
  EXPECT_LT(filtered_mse, raw_mse / 50.0);
}

TEST(LeadFilterFit, TheNoiseGainBoundHolds) {
  // Little noise: the plain least-squares filter buys lead with noise gain.
  const OneAxis training(40'000, 3.0, 0.005, 3);
  const std::vector<LeadFitSeries> series = {training.series()};
  auto free_fit = fit_lead_filter(series, one_axis(100.0));
  auto bounded = fit_lead_filter(series, one_axis(1.0));
  ASSERT_TRUE(free_fit.ok() && bounded.ok());
  EXPECT_GT(free_fit.value().noise_gain[0], 1.05);
  EXPECT_LE(bounded.value().noise_gain[0], 1.0 + 1e-9);
  EXPECT_GT(bounded.value().noise_gain[0], 0.99);  // the bound binds: not smoother than needed
  // The bound costs accuracy on the run, and the filter still beats none.
  EXPECT_GE(bounded.value().blocked_mse_filter_dps2[0],
            free_fit.value().blocked_mse_filter_dps2[0]);
  EXPECT_LT(bounded.value().blocked_mse_filter_dps2[0],
            0.2 * bounded.value().blocked_mse_identity_dps2[0]);
}

TEST(LeadFilterFit, WithoutLagTheAxisKeepsNoFilter) {
  // desired = raw exactly (a sensor without lag or noise): nothing to gain.
  OneAxis a(20'000, 2.0, 0.0, 4);
  a.desired = a.raw;
  const std::vector<LeadFitSeries> series = {a.series()};
  auto fit = fit_lead_filter(series, one_axis(1.0));
  ASSERT_TRUE(fit.ok()) << fit.error().message();
  EXPECT_FALSE(fit.value().kept[0]);
  EXPECT_TRUE(fit.value().filter.is_identity());
}

TEST(LeadFilterFit, ErrorsNameTheOptionOrTheSeries) {
  const OneAxis a(2'000, 2.0, 0.01, 5);
  std::vector<LeadFitSeries> series = {a.series()};
  LeadFitOptions o = one_axis(1.0);
  o.taps = 1;
  EXPECT_EQ(fit_lead_filter(series, o).error().where, "taps");
  o = one_axis(0.5);
  EXPECT_EQ(fit_lead_filter(series, o).error().where, "max_noise_gain");
  series[0].end = a.raw.size() + 1;
  EXPECT_EQ(fit_lead_filter(series, one_axis(1.0)).error().where, "series 0");
  series[0].end = 100;
  auto few = fit_lead_filter(series, one_axis(1.0));
  EXPECT_EQ(few.error().where, "series");
  EXPECT_NE(few.error().what.find("too few rows"), std::string::npos);
}

}  // namespace
}  // namespace gyrogate::model
