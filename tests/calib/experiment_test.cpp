#include "calib/evaluation/experiment.hpp"

#include <gtest/gtest.h>

#include "calib/evaluation/parallel_evaluator.hpp"
#include "calib/evaluation/results_table.hpp"
#include "calib/sim/simulator.hpp"

namespace gyrogate::calib {
namespace {

std::size_t index_of(Method m) {
  for (std::size_t i = 0; i < kAllMethods.size(); ++i) {
    if (kAllMethods[i] == m) return i;
  }
  return kAllMethods.size();
}

std::vector<ConditionInput> conditions_of(const std::vector<ScenarioRecording>& scenario) {
  std::vector<ConditionInput> c;
  for (const ScenarioRecording& r : scenario) {
    c.push_back(ConditionInput::first_rows(r.name, r.recording, r.training_samples));
    c.back().calibration_only = r.name == "sweep";
  }
  return c;
}

// The paper's experiment on the `paper` scenario, with the paper's PSO settings.
class PaperExperiment : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    scenario_ = new std::vector<ScenarioRecording>(paper_scenario(1));
    auto r = run_experiment(conditions_of(*scenario_), ExperimentOptions{});
    ASSERT_TRUE(r.ok()) << r.error().message();
    result_ = new ExperimentResult(std::move(r).value());
  }
  static void TearDownTestSuite() {
    delete result_;
    delete scenario_;
  }
  static inline std::vector<ScenarioRecording>* scenario_ = nullptr;
  static inline ExperimentResult* result_ = nullptr;
};

TEST_F(PaperExperiment, ConditionsAreTheScoredRecordings) {
  ASSERT_EQ(result_->conditions,
            (std::vector<std::string>{"rate_0", "rate_m1", "rate_m20", "moving"}));
  EXPECT_EQ(result_->test_samples, (std::vector<std::size_t>{20000, 19900, 2201, 20000}));
}

TEST_F(PaperExperiment, ImprovedElmBeatsTheStandardElmOnEveryConstantRate) {
  for (const AxisResult& a : result_->axes) {
    for (std::size_t c = 0; c < 3; ++c) {
      EXPECT_LT(a.stats[index_of(Method::kImprovedElm)][c].mse,
                a.stats[index_of(Method::kStandardElm)][c].mse)
          << a.axis << " " << result_->conditions[c];
    }
  }
}

TEST_F(PaperExperiment, FilteringBaselinesKeepTheScaleFactorError) {
  // At -20 deg/s the paper preset's scale error is ~0.6-0.7 deg/s: Kalman and wavelet keep it.
  for (const AxisResult& a : result_->axes) {
    const double raw = a.stats[index_of(Method::kRaw)][2].mae;
    EXPECT_GT(raw, 0.3);
    EXPECT_NEAR(a.stats[index_of(Method::kKalman)][2].mae, raw, 0.05 * raw);
    EXPECT_NEAR(a.stats[index_of(Method::kWavelet)][2].mae, raw, 0.05 * raw);
  }
}

TEST_F(PaperExperiment, TheMovingProfileShowsWhatConstantRatesHide) {
  for (const AxisResult& a : result_->axes) {
    const std::size_t moving = 3;
    const double raw = a.stats[index_of(Method::kRaw)][moving].mae;
    // The paper's model, trained on three constant rates, is worse than no compensation at all
    // on a moving turntable, although it beats everything at constant rates.
    EXPECT_GT(a.stats[index_of(Method::kImprovedElm)][moving].mae, raw);
    EXPECT_LT(a.stats[index_of(Method::kImprovedElm)][0].mae,
              a.stats[index_of(Method::kRaw)][0].mae);
    // Ours, calibrated on a sweep as well, improves on raw everywhere.
    for (std::size_t c = 0; c < 4; ++c) {
      EXPECT_LT(a.stats[index_of(Method::kOurs)][c].mae,
                0.8 * a.stats[index_of(Method::kRaw)][c].mae)
          << a.axis << " " << result_->conditions[c];
    }
  }
}

TEST_F(PaperExperiment, FormatsCarryEveryCell) {
  const std::string md = format_results(*result_, TableFormat::kMarkdown);
  EXPECT_NE(md.find("| rate_m20 | 2201 | MSE |"), std::string::npos);
  EXPECT_NE(md.find("improved ELM (paper)"), std::string::npos);
  const std::string csv = format_results(*result_, TableFormat::kCsv);
  // header + 2 axes x 4 conditions x 6 methods
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 1 + 2 * 4 * 6);
  const std::string json = format_results(*result_, TableFormat::kJson);
  EXPECT_NE(json.find("\"mse_dps2\""), std::string::npos);
  EXPECT_NE(paper_table1_markdown().find("| rate_m20 | MSE | 1.9e-06 | 0.000188 | 10.1 | 0.145 |"),
            std::string::npos);
  ASSERT_TRUE(paper_table1("rate_m1", Method::kKalman).has_value());
  EXPECT_EQ(paper_table1("rate_m1", Method::kKalman)->mae_dps, 1.90e-2);
  EXPECT_FALSE(paper_table1("moving", Method::kKalman).has_value());
}

TEST(Experiment, RejectsBadInputs) {
  const std::vector<ScenarioRecording> s = paper_scenario(3);
  std::vector<ConditionInput> c = {ConditionInput::first_rows("m", s[3].recording, 0)};
  EXPECT_EQ(run_experiment(c, ExperimentOptions{}).error().where, "recordings");
  c = {ConditionInput::first_rows("r", s[0].recording, 100)};
  c[0].test_begin = 50;
  EXPECT_NE(run_experiment(c, ExperimentOptions{}).error().what.find("overlap"), std::string::npos);
  protocol::Recording no_ref = s[0].recording;
  no_ref.has_reference = false;
  c = {ConditionInput::first_rows("n", no_ref, 100)};
  EXPECT_EQ(run_experiment(c, ExperimentOptions{}).error().where, "n");
}

TEST(Experiment, ReportsEverySwarmEvaluationOfEveryLearnedMethodInOrder) {
  const std::vector<ScenarioRecording> scenario = paper_scenario(2);
  ExperimentOptions o;
  o.pso_iterations = 3;
  o.swarm_size = 4;
  std::vector<TrainingProgress> seen;
  o.progress = [&](const TrainingProgress& p) { seen.push_back(p); };
  ASSERT_TRUE(run_experiment(conditions_of(scenario), o).ok());
  // 2 axes x 3 learned methods x (initial swarm + 3 iterations).
  ASSERT_EQ(seen.size(), 2u * 3u * 4u);
  const Method order[] = {Method::kImprovedElm, Method::kStandardElm, Method::kOurs};
  for (std::size_t i = 0; i < seen.size(); ++i) {
    const TrainingProgress& p = seen[i];
    EXPECT_EQ(p.axis, static_cast<int>(i / 12)) << i;
    EXPECT_EQ(p.method, order[(i / 4) % 3]) << i;
    EXPECT_EQ(p.step, static_cast<int>(i % 4) + 1) << i;
    EXPECT_EQ(p.steps, 4);
    EXPECT_EQ(p.task, static_cast<int>(i / 4));
    EXPECT_EQ(p.tasks, 6);
    if (i > 0) {
      EXPECT_GT(p.fraction(), seen[i - 1].fraction()) << i;
    }
  }
  EXPECT_DOUBLE_EQ(seen.back().fraction(), 1.0);
}

TEST(ParallelEvaluator, GivesTheSerialValues) {
  const model::training::PsoObjective f = [](std::span<const double> x) {
    return x[0] * x[0] + x[1];
  };
  std::vector<std::vector<double>> xs;
  for (int i = 0; i < 37; ++i) xs.push_back({0.1 * i, -0.5 * i});
  std::vector<double> serial(xs.size()), parallel(xs.size());
  for (std::size_t i = 0; i < xs.size(); ++i) serial[i] = f(xs[i]);
  for (int threads : {1, 2, 5}) {
    parallel_evaluator(threads)(f, xs, parallel);
    EXPECT_EQ(parallel, serial) << threads;
  }
}

}  // namespace
}  // namespace gyrogate::calib
