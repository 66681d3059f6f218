// The experiment and the model-file training over every axis of the recordings: x and y, and z
// for three-axis recordings; recordings with different axes refused.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "calib/evaluation/experiment.hpp"
#include "calib/sim/gyro_presets.hpp"
#include "calib/sim/simulator.hpp"

namespace gyrogate::calib {
namespace {

protocol::Recording constant_run(const char* preset, double rate_dps, std::size_t n,
                                 std::uint64_t seed) {
  auto r = simulate(TurntableProfile::same(RateProfile::constant(rate_dps)),
                    gyro_preset(preset).value(), kDefaultSampleRateHz, n, seed);
  EXPECT_TRUE(r.ok()) << r.error().message();
  return std::move(r).value();
}

ExperimentOptions quick() {
  ExperimentOptions o;
  o.pso_iterations = 2;
  o.swarm_size = 4;
  o.threads = 1;
  return o;
}

TEST(ExperimentAxes, ThreeAxisRecordingsScoreZAndTrainAModelForIt) {
  const protocol::Recording a = constant_run("stim300", -20.0, 600, 1);
  const protocol::Recording b = constant_run("stim300", -1.0, 600, 2);
  const std::vector<ConditionInput> conditions = {ConditionInput::first_rows("m20", a, 100),
                                                  ConditionInput::first_rows("m1", b, 100)};
  int progress_tasks = 0;
  ExperimentOptions o = quick();
  o.progress = [&](const TrainingProgress& p) { progress_tasks = p.tasks; };
  auto result = run_experiment(conditions, o);
  ASSERT_TRUE(result.ok()) << result.error().message();
  ASSERT_EQ(result.value().axes.size(), 3u);
  EXPECT_EQ(result.value().axes[2].axis, "z");
  EXPECT_EQ(progress_tasks, 9);  // 3 axes x 3 learned methods
  // Raw z is scored against z's reference: its MAE is the z error (bias, scale, noise).
  const model::training::ErrorStats raw_z = result.value().axes[2].stats[0][0];
  double expected = 0.0;
  for (std::size_t i = 100; i < a.size(); ++i)
    expected += std::abs(a.raw_z_dps[i] - a.ref_z_dps[i]);
  EXPECT_DOUBLE_EQ(raw_z.mae, expected / 500.0);
  EXPECT_NE(raw_z.mae, result.value().axes[0].stats[0][0].mae);

  auto file = train_model_file(Method::kImprovedElm, conditions, quick());
  ASSERT_TRUE(file.ok()) << file.error().message();
  ASSERT_EQ(file.value().axes.size(), 3u);
  EXPECT_EQ(file.value().axes[0].axis, "x");
  EXPECT_EQ(file.value().axes[1].axis, "y");
  EXPECT_EQ(file.value().axes[2].axis, "z");
  EXPECT_EQ(file.value().axes[2].training.samples, 200u);
  ASSERT_EQ(model_file_of(result.value(), Method::kOurs).axes.size(), 3u);
}

TEST(ExperimentAxes, TwoAxisRecordingsKeepTwoAxes) {
  const protocol::Recording a = constant_run("paper", -20.0, 400, 1);
  auto file =
      train_model_file(Method::kImprovedElm, {ConditionInput::first_rows("m20", a, 100)}, quick());
  ASSERT_TRUE(file.ok()) << file.error().message();
  EXPECT_EQ(file.value().axes.size(), 2u);
}

TEST(ExperimentAxes, RecordingsWithDifferentAxesAreRefused) {
  const protocol::Recording xyz = constant_run("stim300", -20.0, 400, 1);
  const protocol::Recording xy = constant_run("paper", -1.0, 400, 2);
  const std::vector<ConditionInput> conditions = {ConditionInput::first_rows("xyz", xyz, 100),
                                                  ConditionInput::first_rows("xy", xy, 100)};
  auto result = run_experiment(conditions, quick());
  ASSERT_FALSE(result.ok());
  EXPECT_EQ(result.error().where, "xy");
  EXPECT_EQ(result.error().what,
            "has 2 axes, the first recording 3: all recordings need the same axes");
  auto file = train_model_file(Method::kOurs, conditions, quick());
  ASSERT_FALSE(file.ok());
  EXPECT_EQ(file.error().message(), result.error().message());
}

}  // namespace
}  // namespace gyrogate::calib
