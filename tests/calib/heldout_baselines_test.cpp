// The baselines of the held-out table, tuned on a short calibration run of the simulator
// (stim300 at 200 Hz): their names and order, outputs of the recording's shape, and values:
// the Kalman filter and the wavelet both reduce the noise of a recording at rest.
#include "calib/evaluation/heldout_baselines.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "calib/sim/gyro_presets.hpp"
#include "calib/sim/simulation_scenarios.hpp"
#include "calib/sim/simulator.hpp"

namespace gyrogate::calib {
namespace {

constexpr double kRateHz = 200.0;

class HeldOutBaselines : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    auto params = gyro_preset("stim300");
    ASSERT_TRUE(params);
    params_ = new GyroErrorParams(params.value());
    const double range = gyro_preset_range_of_use_dps("stim300").value();
    auto cal = simulate_plan(calibration_plan(range, 25.0), *params_, kRateHz, 3);
    ASSERT_TRUE(cal) << cal.error().message();
    BaselineOptions o;
    o.experiment.pso_iterations = 5;
    o.experiment.swarm_size = 6;
    o.experiment.threads = 1;
    o.decimation = 5;
    auto m = tuned_baselines(cal.value(), o);
    ASSERT_TRUE(m) << m.error().message();
    methods_ = new std::vector<HeldOutMethod>(std::move(m).value());
  }
  static void TearDownTestSuite() {
    delete methods_;
    delete params_;
  }
  static protocol::Recording constant(double rate_dps) {
    SimulationPlan plan;
    SimulationSegment s;
    s.duration_s = 10.0;
    s.rates.x = s.rates.y = s.rates.z = RateProfile::constant(rate_dps);
    s.temperature = TemperatureProfile::constant(25.0);
    plan.segments.push_back(s);
    return simulate_plan(plan, *params_, kRateHz, 11).value();
  }
  static double mse(const std::vector<double>& out, const std::vector<double>& ref) {
    double s = 0.0;
    for (std::size_t i = 0; i < out.size(); ++i) s += (out[i] - ref[i]) * (out[i] - ref[i]);
    return s / static_cast<double>(out.size());
  }
  static inline GyroErrorParams* params_ = nullptr;
  static inline std::vector<HeldOutMethod>* methods_ = nullptr;
};

TEST_F(HeldOutBaselines, FourMethodsInOrderEachGivingEveryAxis) {
  ASSERT_EQ(methods_->size(), 4U);
  EXPECT_EQ((*methods_)[0].name, to_string(Method::kImprovedElm));
  EXPECT_EQ((*methods_)[1].name, to_string(Method::kStandardElm));
  EXPECT_EQ((*methods_)[2].name, to_string(Method::kKalman));
  EXPECT_EQ((*methods_)[3].name, to_string(Method::kWavelet));
  const protocol::Recording r = constant(50.0);
  for (const HeldOutMethod& m : *methods_) {
    const auto out = m.run(r);
    ASSERT_TRUE(out) << m.name << ": " << out.error().message();
    ASSERT_EQ(out.value().size(), 3U) << m.name;
    for (const auto& axis : out.value()) EXPECT_EQ(axis.size(), r.size()) << m.name;
  }
}

TEST_F(HeldOutBaselines, FiltersReduceTheNoiseAtRest) {
  const protocol::Recording r = constant(0.0);
  for (const std::size_t k : {2U, 3U}) {  // Kalman, wavelet
    const auto out = (*methods_)[k].run(r).value();
    for (std::size_t a = 0; a < 3; ++a) {
      EXPECT_LT(mse(out[a], r.ref_dps(a)), mse(r.raw_dps(a), r.ref_dps(a)))
          << (*methods_)[k].name << " axis " << a;
    }
  }
}

TEST_F(HeldOutBaselines, ACalibrationRunWithoutReferenceIsRefused) {
  protocol::Recording r = constant(0.0);
  r.has_reference = false;
  const auto m = tuned_baselines(r, {});
  ASSERT_FALSE(m);
  EXPECT_THAT(m.error().message(), ::testing::HasSubstr("calibration run"));
}

}  // namespace
}  // namespace gyrogate::calib
