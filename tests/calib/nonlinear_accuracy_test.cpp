// Where the ELM earns its place (issue 27): ours v2 trained on the calibration scenario of a
// gyro with its nonlinear and environmental errors (calib/sim/gyro_presets.hpp: g and g^2
// sensitivity, scale asymmetry and cubic, the bias' temperature curve, thermal hysteresis, the
// rate of temperature change), scored on held-out recordings that excite them otherwise (other
// tilts, another centrifuge radius, other shaker frequencies, another thermal cycle, all at
// once), against
//  - the causal floor of these errors: the same gyro without them (`--errors none`: the linear
//    gyro, same noise draws), calibrated the same way; what is left there is the noise and the
//    sensor's lag, which the compensation v3 contracts keep (its lead filter is the identity),
//    so no compensation held to them can beat it;
//  - the same model without its residual networks (the lead filter and linear stage alone);
//  - raw.
// Figures: docs/model.md.
#include <cstdio>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "calib/evaluation/gyro_model_training.hpp"
#include "calib/evaluation/model_evaluation.hpp"
#include "calib/sim/simulate_request.hpp"
#include "calib/sim/simulation_scenarios.hpp"

namespace gyrogate::calib {
namespace {

std::vector<ScenarioRecording> simulated_mpu6000(const std::string& scenario, std::uint64_t seed,
                                                 const std::string& errors) {
  SimulateRequest request;
  request.scenario = scenario;
  request.preset = "mpu6000";
  request.seed = seed;
  request.errors = errors;
  auto out = simulate_request(request);
  EXPECT_TRUE(out.ok()) << out.error().message();
  return out.ok() ? std::move(out.value().recordings) : std::vector<ScenarioRecording>{};
}

const AxisEvaluation* evaluation_of(const std::vector<RecordingEvaluation>& results,
                                    const std::string& name, std::size_t axis) {
  for (const RecordingEvaluation& r : results) {
    if (r.name == name) return &r.axes.at(axis);
  }
  return nullptr;
}

// Ours v2 trained on the calibration run (seed 3) of the mpu6000 with `errors`, and the
// held-out recordings (seed 7) of the same gyro.
struct Calibrated {
  model::GyroModelFile file;
  std::vector<ScenarioRecording> held;
};

Calibrated calibrated(const std::string& errors) {
  const std::vector<ScenarioRecording> calibration = simulated_mpu6000("calibration", 3, errors);
  EXPECT_EQ(calibration.size(), 1u);
  if (calibration.size() != 1) return {};
  const protocol::Recording& cal = calibration[0].recording;
  EXPECT_TRUE(cal.has_acc);
  const std::vector<ConditionInput> train = {{"calibration", &cal, 0, cal.size(), 0, 0, true}};
  auto trained = train_gyro_model_file(train, GyroModelTrainingOptions{});
  EXPECT_TRUE(trained.ok()) << trained.error().message();
  if (!trained.ok()) return {};
  return {trained.value().file, simulated_mpu6000("heldout", 7, errors)};
}

std::vector<RecordingEvaluation> evaluated(const model::GyroModelFile& file,
                                           const std::vector<ScenarioRecording>& held) {
  std::vector<ConditionInput> test;
  for (const ScenarioRecording& r : held) {
    test.push_back({r.name, &r.recording, 0, 0, 0, r.recording.size()});
  }
  AnyModelFile any;
  any.gyro = file;
  auto out = evaluate_model_file(any, test);
  EXPECT_TRUE(out.ok()) << out.error().message();
  return out.ok() ? std::move(out).value() : std::vector<RecordingEvaluation>{};
}

TEST(OursWithResiduals, StayWithinTheCausalFloorOfTheEnvironmentalErrors) {
  const Calibrated gyro = calibrated("all");
  const Calibrated linear_gyro = calibrated("none");
  const model::GyroModelFile& file = gyro.file;
  std::printf("%s\n", file.training.notes.c_str());
  // The linear stage takes the g-sensitivity (linear in the specific force); the networks what
  // is left of the thermal errors.
  EXPECT_TRUE(file.model.linear.uses_acceleration()) << file.training.notes;
  int networks = 0;
  for (const auto& r : file.model.residual) networks += r ? 1 : 0;
  EXPECT_GE(networks, 2) << file.training.notes;

  model::GyroModelFile without_residuals = file;
  without_residuals.model.residual = {};
  const std::vector<RecordingEvaluation> ours = evaluated(file, gyro.held);
  const std::vector<RecordingEvaluation> linear = evaluated(without_residuals, gyro.held);
  const std::vector<RecordingEvaluation> floor = evaluated(linear_gyro.file, linear_gyro.held);
  ASSERT_FALSE(ours.empty());
  ASSERT_FALSE(floor.empty());

  // The recordings of the environmental errors: what the networks are for.
  const std::vector<std::string> environmental = {"heldout-tilt",         "heldout-centrifuge",
                                                  "heldout-shaker",       "heldout-thermal-cycle",
                                                  "heldout-thermal-ramp", "heldout-combined"};
  double excess_ours = 0.0, excess_linear = 0.0;
  for (const std::string& name : environmental) {
    for (std::size_t a = 0; a < 3; ++a) {
      const AxisEvaluation* o = evaluation_of(ours, name, a);
      const AxisEvaluation* l = evaluation_of(linear, name, a);
      const AxisEvaluation* f = evaluation_of(floor, name, a);
      ASSERT_NE(o, nullptr) << name;
      ASSERT_NE(l, nullptr) << name;
      ASSERT_NE(f, nullptr) << name;
      const double causal = f->all.model_mse_dps2;
      std::printf("%s %zu: ours %.3f, linear stage %.3f, raw %.3f causal floors\n", name.c_str(), a,
                  o->all.model_mse_dps2 / causal, l->all.model_mse_dps2 / causal,
                  o->all.raw_mse_dps2 / causal);
      excess_ours += o->all.model_mse_dps2 / causal - 1.0;
      excess_linear += l->all.model_mse_dps2 / causal - 1.0;
      // The bound (measured at most 1.22 over calibration/held-out seeds 3/7, 5/9,
      // 11/13 and 1/2: docs/model.md).
      EXPECT_LE(o->all.model_mse_dps2, 1.3 * causal) << name << " " << a;
      EXPECT_LT(o->all.model_mse_dps2, o->all.raw_mse_dps2) << name << " " << a;
      EXPECT_LE(o->all.model_mse_dps2, 1.15 * l->all.model_mse_dps2) << name << " " << a;
    }
  }
  std::printf("excess over the causal floor, summed: ours %.3f, linear stage %.3f\n", excess_ours,
              excess_linear);
  // Measured 0.61 (seeds 3/7) and 0.64 (5/9): the networks remove the thermal part, most of
  // what the linear stage leaves (thermal cycle x: 0.53 -> 0.07 of the floor).
  EXPECT_LT(excess_ours, 0.75 * excess_linear);
  // Everywhere else (motion, vibration, outside the range) the networks change little.
  for (const RecordingEvaluation& r : ours) {
    for (std::size_t a = 0; a < r.axes.size(); ++a) {
      const AxisEvaluation* l = evaluation_of(linear, r.name, a);
      ASSERT_NE(l, nullptr) << r.name;
      std::printf("%s %zu: ours / linear stage %.4f\n", r.name.c_str(), a,
                  r.axes[a].all.model_mse_dps2 / l->all.model_mse_dps2);
      EXPECT_LT(r.axes[a].all.model_mse_dps2, r.axes[a].all.raw_mse_dps2) << r.name << " " << a;
      EXPECT_LE(r.axes[a].all.model_mse_dps2, 1.15 * l->all.model_mse_dps2) << r.name << " " << a;
    }
  }
}

}  // namespace
}  // namespace gyrogate::calib
