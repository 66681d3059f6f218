#include "model/training/lead_filter_fit.hpp"

#include <cmath>
#include <numbers>
#include <vector>

#include <gtest/gtest.h>

#include "tests/model/test_data.hpp"

namespace gyrogate::model::training {
namespace {

constexpr double kRateHz = 2000.0;
const SensorDynamics kStim300{2, 262.0, kRateHz};  // the simulator's STIM300 preset's low-pass
constexpr double kErrorBound = 1.05;

// The rate `kind` at time t [deg/s]: a calibration chirp 0.5 -> 40 Hz of 20 deg/s over
// duration_s, a sine of `hz`, or steps of 20 deg/s every 0.1 s (instantaneous).
double motion(const std::string& kind, double t, double duration_s, double hz) {
  if (kind == "chirp") {
    const double phase = 0.5 * t + 0.5 * (40.0 - 0.5) / duration_s * t * t;
    return 20.0 * std::sin(2.0 * std::numbers::pi * phase);
  }
  if (kind == "sine") return 3.0 * std::sin(2.0 * std::numbers::pi * hz * t);
  return std::fmod(std::floor(t / 0.1), 2.0) == 0.0 ? 0.0 : 20.0;
}

// One axis: raw = sensor(desired) + white noise (or a first-order exponential lag of
// lag_samples when lag_samples > 0: a sensor outside the identified family).
struct OneAxis {
  std::vector<double> raw, desired;

  OneAxis(const std::string& kind, int samples, const SensorDynamics& sensor, double noise_dps,
          std::uint64_t seed, double hz = 0.0, double lag_samples = 0.0) {
    testing::Gaussian g(seed);
    const Biquad q = sensor.biquad();
    const double alpha = lag_samples > 0.0 ? std::exp(-1.0 / lag_samples) : 0.0;
    double x1 = 0, x2 = 0, y1 = 0, y2 = 0;
    for (int n = 0; n < samples; ++n) {
      const double u = motion(kind, n / kRateHz, samples / kRateHz, hz);
      double y = 0.0;
      if (lag_samples > 0.0) {
        y = n == 0 ? u : alpha * y1 + (1.0 - alpha) * u;
      } else {
        if (n == 0) x1 = x2 = y1 = y2 = u;
        y = q.b0 * u + q.b1 * x1 + q.b2 * x2 - q.a1 * y1 - q.a2 * y2;
      }
      x2 = x1;
      x1 = u;
      y2 = y1;
      y1 = y;
      desired.push_back(u);
      raw.push_back(y + noise_dps * g());
    }
  }

  std::vector<LeadFitSeries> series() const {
    LeadFitSeries s;
    s.raw_dps[0] = raw;
    s.desired_dps[0] = desired;
    s.end = raw.size();
    return {s};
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

// One axis at 2 kHz; max_error_over_raw 1.05 (the default, 1, leaves the identity).
LeadFitOptions one_axis(double max_noise_gain = 1.0, double max_error_over_raw = kErrorBound) {
  LeadFitOptions o;
  o.axes = 1;
  o.max_noise_gain = max_noise_gain;
  o.sample_rate_hz = kRateHz;
  o.contracts.max_error_over_raw = max_error_over_raw;
  return o;
}

std::span<const double> taps_of(const LeadFilter& f) {
  return std::span<const double>(f.coefficients[0].data(), static_cast<std::size_t>(f.taps));
}

class LeadFilterFitStim300 : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    const OneAxis training("chirp", 60'000, kStim300, 0.1, 1);
    auto fit = fit_lead_filter(training.series(), one_axis());
    ASSERT_TRUE(fit.ok()) << fit.error().message();
    result_ = new LeadFitResult(fit.value());
  }
  static void TearDownTestSuite() {
    delete result_;
    result_ = nullptr;
  }
  static inline LeadFitResult* result_ = nullptr;
};

TEST_F(LeadFilterFitStim300, IdentifiesTheSensorAndMeetsEveryContractOnTheTrueOne) {
  const LeadFitResult& r = *result_;
  ASSERT_TRUE(r.kept[0]) << r.why[0];
  ASSERT_TRUE(r.filter.validate().ok());
  EXPECT_EQ(r.filter.sensor[0].order, 2);
  EXPECT_NEAR(r.filter.sensor[0].cutoff_hz, 262.0, 8.0);
  EXPECT_LE(r.noise_gain[0], 1.0 + 1e-5);
  // Judged on the simulator's true filter, not only the identified one.
  const LeadResponse truth = lead_response(kStim300, taps_of(r.filter));
  EXPECT_LE(truth.max_gain_db, 0.5);
  EXPECT_LE(truth.max_error_ratio, kErrorBound + 1e-3);
  EXPECT_LE(truth.compensated.overshoot_percent, truth.raw.overshoot_percent + 2.0);
  EXPECT_LE(truth.compensated.settling_ms, truth.raw.settling_ms + 1.0);
  for (const MagnitudeAt& m : truth.vibration) EXPECT_LE(m.compensated_db, 0.5) << m.frequency_hz;
  // In band, what the contracts leave: the lag at 10 Hz a good part below the raw's 1.62 samples
  // (a +0.5 dB gain bound lets no causal filter remove it all).
  EXPECT_GT(truth.raw_lag_10hz_samples, 1.5);
  EXPECT_LT(truth.compensated_lag_10hz_samples, 0.8 * truth.raw_lag_10hz_samples);
}

TEST_F(LeadFilterFitStim300, VibrationWithinTheErrorBoundAndShocksBetterThanRaw) {
  const LeadFilter& f = result_->filter;
  for (double hz : {10.0, 60.0, 120.0, 200.0, 400.0, 900.0}) {
    const OneAxis held("sine", 8'000, kStim300, 0.1, 2, hz);
    const double raw = mse(held.raw, held.desired, 100);
    const double ours = mse(filtered(f, held.raw), held.desired, 100);
    EXPECT_LE(ours, kErrorBound * kErrorBound * raw) << hz << " Hz";
    if (hz == 10.0) {
      EXPECT_LT(ours, 0.9 * raw);
    }
  }
  const OneAxis shocks("steps", 8'000, kStim300, 0.1, 3);
  EXPECT_LT(mse(filtered(f, shocks.raw), shocks.desired, 100),
            mse(shocks.raw, shocks.desired, 100));
  // Without noise: the steps' overshoot is the step response's.
  const OneAxis clean("steps", 2'000, kStim300, 0.0, 4);
  const std::vector<double> out = filtered(f, clean.raw);
  double peak = 0.0;
  for (std::size_t n = 200; n < 400; ++n) peak = std::max(peak, out[n]);
  const LeadResponse truth = lead_response(kStim300, taps_of(f));
  EXPECT_LE(peak / 20.0 - 1.0, (truth.raw.overshoot_percent + 2.0) / 100.0 + 1e-9);
}

TEST(LeadFilterFit, ASensorOutsideTheFamilyStillGetsASafeFilter) {
  // A first-order exponential lag of 2 samples: the identified bilinear filter only approximates
  // it; the design is still at least as close as raw on a 7 Hz sine.
  const OneAxis training("chirp", 40'000, SensorDynamics{}, 0.05, 5, 0.0, 2.0);
  auto fit = fit_lead_filter(training.series(), one_axis());
  ASSERT_TRUE(fit.ok()) << fit.error().message();
  ASSERT_TRUE(fit.value().kept[0]) << fit.value().why[0];
  EXPECT_EQ(fit.value().filter.sensor[0].order, 1);
  const OneAxis held("sine", 8'000, SensorDynamics{}, 0.05, 6, 7.0, 2.0);
  const double raw = mse(held.raw, held.desired, 100);
  const double ours = mse(filtered(fit.value().filter, held.raw), held.desired, 100);
  EXPECT_LT(ours, 0.8 * raw);
}

TEST(LeadFilterFit, TheNoiseGainBoundHolds) {
  // Little noise: a looser bound buys lead with noise gain; the default bound of 1 holds and binds.
  const OneAxis training("chirp", 40'000, kStim300, 0.005, 7);
  const auto gain = [](const LeadFilter& f) {
    double sum = 0.0;
    for (int k = 0; k < f.taps; ++k)
      sum += std::pow(f.coefficients[0][static_cast<std::size_t>(k)], 2);
    return sum;
  };
  auto loose = design_lead_filter(training.series(), {kStim300}, one_axis(1.5));
  auto bounded = design_lead_filter(training.series(), {kStim300}, one_axis(1.0));
  ASSERT_TRUE(loose.ok() && bounded.ok());
  EXPECT_GT(gain(loose.value()), 1.05);
  EXPECT_LE(gain(bounded.value()), 1.0 + 1e-9);
  EXPECT_GT(gain(bounded.value()), 0.99);
}

TEST(LeadFilterFit, NeverFartherThanRawAtAnyFrequencyLeavesTheIdentity) {
  // The default error bound: the sensor is identified (for the dynamics report), the filter is the
  // identity, and why says so.
  const OneAxis training("chirp", 40'000, kStim300, 0.1, 12);
  auto fit = fit_lead_filter(training.series(), one_axis(1.0, 1.0));
  ASSERT_TRUE(fit.ok()) << fit.error().message();
  EXPECT_FALSE(fit.value().kept[0]);
  EXPECT_TRUE(fit.value().filter.is_identity());
  EXPECT_EQ(fit.value().filter.sensor[0].order, 2);
  EXPECT_NE(fit.value().why[0].find("max_error_over_raw is 1"), std::string::npos);
}

TEST(LeadFilterFit, WithoutLagTheAxisKeepsNoFilter) {
  OneAxis a("chirp", 20'000, SensorDynamics{}, 0.0, 8);
  auto fit = fit_lead_filter(a.series(), one_axis());
  ASSERT_TRUE(fit.ok()) << fit.error().message();
  EXPECT_FALSE(fit.value().kept[0]);
  EXPECT_TRUE(fit.value().filter.is_identity());
  EXPECT_TRUE(fit.value().filter.sensor[0].none());
  EXPECT_EQ(fit.value().why[0], "no sensor lag identified");
}

TEST(LeadFilterFit, TheCausalFloorsDesignFitsTheRecordingItScores) {
  // design_lead_filter on a recording of its own, under the same contracts, does at least as
  // well there as the filter fitted on the calibration chirp.
  const OneAxis training("chirp", 40'000, kStim300, 0.1, 9);
  auto fit = fit_lead_filter(training.series(), one_axis());
  ASSERT_TRUE(fit.ok());
  const OneAxis held("steps", 8'000, kStim300, 0.1, 10);
  LeadFitOptions mse_only = one_axis();
  mse_only.lag_weight = 0.0;  // the floor is the best MSE, not the best lag
  auto oracle = design_lead_filter(held.series(), fit.value().filter.sensor, mse_only);
  ASSERT_TRUE(oracle.ok()) << oracle.error().message();
  const double ours = mse(filtered(fit.value().filter, held.raw), held.desired, 100);
  const double best = mse(filtered(oracle.value(), held.raw), held.desired, 100);
  EXPECT_LE(best, ours * (1.0 + 1e-3));
  EXPECT_TRUE(lead_response(fit.value().filter.sensor[0],
                            std::span<const double>(oracle.value().coefficients[0].data(), 32),
                            one_axis().contracts)
                  .meets_contracts);
}

TEST(LeadFilterFit, ErrorsNameTheOptionOrTheSeries) {
  const OneAxis a("chirp", 2'000, kStim300, 0.01, 11);
  std::vector<LeadFitSeries> series = a.series();
  LeadFitOptions o = one_axis();
  o.taps = 1;
  EXPECT_EQ(fit_lead_filter(series, o).error().where, "taps");
  EXPECT_EQ(fit_lead_filter(series, one_axis(0.5)).error().where, "max_noise_gain");
  o = one_axis();
  o.sample_rate_hz = 0.0;
  EXPECT_EQ(fit_lead_filter(series, o).error().where, "sample_rate_hz");
  series[0].end = a.raw.size() + 1;
  EXPECT_EQ(fit_lead_filter(series, one_axis()).error().where, "series 0");
  series[0].end = 100;
  auto few = fit_lead_filter(series, one_axis());
  EXPECT_EQ(few.error().where, "series");
  EXPECT_NE(few.error().what.find("too few rows"), std::string::npos);
}

}  // namespace
}  // namespace gyrogate::model::training
