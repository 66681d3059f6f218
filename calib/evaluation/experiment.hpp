// The paper's experiment (its Table 1), and our variant beside it: train every method on the
// training part of the recordings, compensate every test part, score MAE and MSE against the
// turntable.
//
// Methods:
//  - raw: the uncompensated gyro.
//  - improved ELM (paper): one-input ELM with c/(1+exp(-a(x-b))), L, a, b, c by PSO with the
//    paper's preset (swarm 20, 100 iterations, its bounds, training-set MSE).
//  - ELM (sigmoid): the standard ELM; PSO (same settings) searches L only.
//  - Kalman: scalar random-walk filter, q tuned on the training set (r measured there as the
//    variance of raw - reference). Run causally over each test recording.
//  - wavelet: db4 soft thresholding, universal threshold with the MAD noise estimate, 5 levels,
//    applied offline to each whole test recording (non-causal: it sees the future).
//  - ours: a k-tap delay-line ELM that learns the correction (reference - raw) rather than the
//    rate (improved activation, PSO fitness on a hold-out split), output weights refined by Ceres
//    under a Huber loss, trained on the paper's training rows plus any calibration run (a rate
//    sweep with motion): three constant rates cannot teach a model about the rates in between or
//    about motion, so without such a run no learned map is safe on a moving platform.
// The ELMs, ours included, run through model::AxisCompensator, i.e. exactly what the gateway runs,
// over each recording from its first sample, so the test part's delay line is primed by the
// samples before it.
//
// Each axis is trained and scored on its own, for every axis the recordings have (x and y, and z
// when they are three-axis recordings; all recordings must have the same axes). Recordings without
// a training part (the moving profile) are test-only: a constant-rate training set cannot teach a
// model about motion, and the table shows what each method does there.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "base/axes.hpp"
#include "base/expected.hpp"
#include "calib/baselines/kalman_filter.hpp"
#include "calib/baselines/wavelet_denoise.hpp"
#include "model/elm.hpp"
#include "model/model_file.hpp"
#include "model/training/refine.hpp"
#include "model/training/trainer.hpp"
#include "protocol/recording_csv.hpp"

namespace gyrogate::calib {

enum class Method { kRaw, kImprovedElm, kStandardElm, kKalman, kWavelet, kOurs };
inline constexpr std::array<Method, 6> kAllMethods = {Method::kRaw,         Method::kImprovedElm,
                                                      Method::kStandardElm, Method::kKalman,
                                                      Method::kWavelet,     Method::kOurs};
[[nodiscard]] std::string_view to_string(Method method);   // "improved ELM (paper)", ...
[[nodiscard]] std::string_view method_key(Method method);  // "improved_elm", ... (CSV/JSON)

// One recording of the experiment: rows [train_begin, train_end) train (none when equal), rows
// [test_begin, test_end) are scored. The two ranges must not overlap.
struct ConditionInput {
  std::string name;
  const protocol::Recording* recording = nullptr;  // not owned; must have a reference
  std::size_t train_begin = 0;
  std::size_t train_end = 0;
  std::size_t test_begin = 0;
  std::size_t test_end = 0;
  // A calibration run beyond the paper's protocol: its training rows train our variant only (the
  // paper's methods keep the paper's training set), and it is not scored (test range ignored).
  bool calibration_only = false;

  // The paper's split: the first n rows train, the rest test.
  static ConditionInput first_rows(std::string name, const protocol::Recording& r, std::size_t n) {
    return {std::move(name), &r, 0, n, n, r.size()};
  }
};

// Where the training of the learned methods stands: reported after each particle-swarm
// evaluation (the initial swarm, then each iteration) of each (axis, learned method).
struct TrainingProgress {
  int axis = 0;  // 0: x, 1: y, 2: z
  Method method = Method::kImprovedElm;
  int step = 0;   // swarm evaluations done for this (axis, method), 1 .. steps
  int steps = 0;  // pso_iterations + 1
  int task = 0;   // index of this (axis, method) among all tasks, 0 .. tasks - 1
  int tasks = 0;  // axes (2 or 3) x 3 learned methods

  // Fraction of the whole training done, in (0, 1].
  [[nodiscard]] double fraction() const {
    return (task + static_cast<double>(step) / steps) / tasks;
  }
};
using TrainingProgressCallback = std::function<void(const TrainingProgress&)>;

struct ExperimentOptions {
  std::uint64_t seed = 1;  // PSO and hidden-layer seed
  int pso_iterations = 100;
  int swarm_size = 20;
  int ours_delay_taps = 8;
  int threads = 0;           // PSO evaluation threads; 0: all cores
  bool keep_series = false;  // keep each method's compensated test series (for the report)
  // Called in the thread that runs the experiment; empty: no reports. Our variant's Ceres
  // refinement after its search is not reported (it takes a fraction of the search's time).
  TrainingProgressCallback progress;
};

struct AxisResult {
  std::string axis;  // "x", "y" or "z"
  // stats[method index in kAllMethods][condition index]
  std::vector<std::vector<model::training::ErrorStats>> stats;
  model::training::TrainReport improved;
  model::training::TrainReport standard;
  model::training::TrainReport ours;
  KalmanTuning kalman;
  // With keep_series: series[method][condition] over the condition's test rows [deg/s].
  std::vector<std::vector<std::vector<double>>> series;
  // floor_mse_dps2[condition]: the floor's MSE over the test rows, for a recording with the
  // floor columns (simulated; calib/evaluation/floor_metrics.hpp), else nullopt.
  std::vector<std::optional<double>> floor_mse_dps2;
};

struct ExperimentResult {
  std::vector<std::string> conditions;
  std::vector<std::size_t> test_samples;
  std::vector<AxisResult> axes;  // x, y (and z), in that order
};

// MAE and MSE of estimate against reference, element by element (equal sizes, at least one).
[[nodiscard]] model::training::ErrorStats score_series(std::span<const double> estimate,
                                                       std::span<const double> reference);

// Errors: no condition with training rows, a recording without reference, recordings with
// different axes (two and three), a range beyond its recording, or a failing method (named).
[[nodiscard]] Expected<ExperimentResult> run_experiment(
    const std::vector<ConditionInput>& conditions, const ExperimentOptions& options);

// Trains one of the learned methods (kImprovedElm, kStandardElm, kOurs) on the given training
// rows of one axis, with the experiment's settings. `on_swarm_step(step)` (if set) is called
// after each swarm evaluation, step = 1 .. pso_iterations + 1.
[[nodiscard]] Expected<model::training::TrainReport> train_method(
    Method method, std::span<const model::training::AxisSeries> train,
    const ExperimentOptions& options, const std::function<void(int step)>& on_swarm_step = {});

// Trains `method` (kImprovedElm, kStandardElm, kOurs) on the training rows of every condition
// that has them (calibration runs included) for every axis of the recordings, into one model
// file with axes "x", "y" (and "z"). After each axis, `on_axis(axis, report)` (if set); during
// it, `on_swarm_step(axis, step)` as train_method says. Errors: no condition, recordings with
// different axes, a failing training (prefixed by "axis NAME").
[[nodiscard]] Expected<model::AxisModelFile> train_model_file(
    Method method, const std::vector<ConditionInput>& conditions, const ExperimentOptions& options,
    const std::function<void(std::size_t axis, const model::training::TrainReport& report)>&
        on_axis = {},
    const std::function<void(std::size_t axis, int step)>& on_swarm_step = {});

// The model file of one method (kImprovedElm, kStandardElm or kOurs) for every axis of the
// result ("x", "y" and "z" when present).
[[nodiscard]] model::AxisModelFile model_file_of(const ExperimentResult& result, Method method);

// Compensates one axis' raw series with a model through model::AxisCompensator, from sample 0.
[[nodiscard]] std::vector<double> compensate_series(const model::AxisModel& model,
                                                    std::span<const double> raw_dps,
                                                    std::span<const double> temp_degC);

}  // namespace gyrogate::calib
