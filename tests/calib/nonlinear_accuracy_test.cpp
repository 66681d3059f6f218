// Where the ELM earns its place (issue 27): ours v2 trained on the calibration scenario of a
// gyro with its nonlinear and environmental errors (calib/sim/gyro_presets.hpp: g and g^2
// sensitivity, scale asymmetry and cubic, the bias' temperature curve, thermal hysteresis, the
// rate of temperature change), scored on held-out recordings that excite them otherwise (other
// tilts, another centrifuge radius, other shaker frequencies, another thermal cycle, all at
// once), against the same model without its residual networks (the linear stage alone) and
// against raw. Figures: docs/model.md.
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

std::vector<ScenarioRecording> simulated_with_errors(const std::string& scenario,
                                                     std::uint64_t seed) {
  SimulateRequest request;
  request.scenario = scenario;
  request.preset = "mpu6000";
  request.seed = seed;  // every error term of the preset (request.errors: all)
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

TEST(OursWithResiduals, LearnTheEnvironmentalErrorsAndNeverWorsenTheLinearStage) {
  const std::vector<ScenarioRecording> calibration = simulated_with_errors("calibration", 3);
  ASSERT_EQ(calibration.size(), 1u);
  const protocol::Recording& cal = calibration[0].recording;
  ASSERT_TRUE(cal.has_acc);
  const std::vector<ConditionInput> train = {{"calibration", &cal, 0, cal.size(), 0, 0, true}};
  auto trained = train_gyro_model_file(train, GyroModelTrainingOptions{});
  ASSERT_TRUE(trained.ok()) << trained.error().message();
  const model::GyroModelFile& file = trained.value().file;
  std::printf("%s\n", file.training.notes.c_str());
  int networks = 0;
  bool acceleration = false;
  for (const auto& r : file.model.residual) {
    if (!r) continue;
    ++networks;
    acceleration = acceleration || r->inputs.needs_acceleration();
  }
  EXPECT_GE(networks, 2) << file.training.notes;
  EXPECT_TRUE(acceleration) << file.training.notes;

  AnyModelFile ours;
  ours.gyro = file;
  AnyModelFile linear = ours;
  linear.gyro->model.residual = {};
  const std::vector<ScenarioRecording> held = simulated_with_errors("heldout", 7);
  std::vector<ConditionInput> test;
  for (const ScenarioRecording& r : held) {
    test.push_back({r.name, &r.recording, 0, 0, 0, r.recording.size()});
  }
  auto with = evaluate_model_file(ours, test);
  auto without = evaluate_model_file(linear, test);
  ASSERT_TRUE(with.ok()) << with.error().message();
  ASSERT_TRUE(without.ok()) << without.error().message();

  // The recordings of the environmental errors: what the networks are for.
  const std::vector<std::string> environmental = {"heldout-tilt",         "heldout-centrifuge",
                                                  "heldout-shaker",       "heldout-thermal-cycle",
                                                  "heldout-thermal-ramp", "heldout-combined"};
  double excess_ours = 0.0, excess_linear = 0.0;
  for (const std::string& name : environmental) {
    for (std::size_t a = 0; a < 3; ++a) {
      const AxisEvaluation* o = evaluation_of(with.value(), name, a);
      const AxisEvaluation* l = evaluation_of(without.value(), name, a);
      ASSERT_NE(o, nullptr) << name;
      ASSERT_NE(l, nullptr) << name;
      const double floor = *o->floor_mse_dps2;
      std::printf("%s %zu: ours %.3f, linear stage %.3f, raw %.3f floors\n", name.c_str(), a,
                  o->all.model_mse_dps2 / floor, l->all.model_mse_dps2 / floor,
                  o->all.raw_mse_dps2 / floor);
      excess_ours += o->all.model_mse_dps2 / floor - 1.0;
      excess_linear += l->all.model_mse_dps2 / floor - 1.0;
      EXPECT_LT(o->all.model_mse_dps2, o->all.raw_mse_dps2) << name << " " << a;
      EXPECT_LE(o->all.model_mse_dps2, 1.15 * l->all.model_mse_dps2) << name << " " << a;
    }
  }
  std::printf("excess over the floor, summed: ours %.3f, linear stage %.3f\n", excess_ours,
              excess_linear);
  EXPECT_LT(excess_ours, 0.6 * excess_linear);
  // Everywhere else (motion, vibration, outside the range) the networks change little.
  for (const RecordingEvaluation& r : with.value()) {
    for (std::size_t a = 0; a < r.axes.size(); ++a) {
      const AxisEvaluation* l = evaluation_of(without.value(), r.name, a);
      std::printf("%s %zu: ours / linear stage %.4f\n", r.name.c_str(), a,
                  r.axes[a].all.model_mse_dps2 / l->all.model_mse_dps2);
      EXPECT_LT(r.axes[a].all.model_mse_dps2, r.axes[a].all.raw_mse_dps2) << r.name << " " << a;
      EXPECT_LE(r.axes[a].all.model_mse_dps2, 1.15 * l->all.model_mse_dps2) << r.name << " " << a;
    }
  }
}

}  // namespace
}  // namespace gyrogate::calib
