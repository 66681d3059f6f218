// Training of "ours" v2: one GyroModel (model/gyro_model.hpp) for one gyro over all of its axes
// (1 to 3), from recordings with a turntable reference.
//
//  1. Linear stage (model/training/linear_stage_fit.hpp): fitted robustly on the steady training
//     rows (on every axis the reference changed by at most max_linear_reference_step_dps per
//     sample over the last 16 samples: the sensor's lag has settled; a memoryless stage fitted
//     through chirps and ramps absorbs the lag into its scale), or on every row when fewer than
//     1 000 are steady; subsampled evenly to at most max_linear_samples. The bias polynomial's
//     degree is bias_degree, or when unset 1 if the training temperatures span at least
//     min_temp_span_degC, else 0; with that span the scale's temperature slope K(T) is tried
//     too (scale_temperature), after the structure below is chosen without it, and kept when
//     the data determine it (its leverage below over the grid at the lowest and the highest
//     training temperature at most max_leverage) and the blocked validation below with it is
//     more than 0.5 % lower; then, the same way, the acceleration sensitivity H on the
//     accelerometer axes that span min_acc_span_g (acceleration_sensitivity): the bias that
//     tilt, an offset spin or a shaker adds in proportion to the specific force, linear and so
//     the linear stage's (what is not linear in it is left to the residuals). Its structure is
//     what the
//     reference rates determine: the
//     full matrix K when they separate the axes (the references of the n axes and a constant
//     are linearly independent), else K diagonal (the paper's runs turn every axis at the same
//     rate); the quadratic term when every axis shows 3 or more reference rates, scale when 2 or
//     more, else the bias alone (one constant rate). Among the structures so allowed (K diagonal
//     or full, with or without the quadratic) those the data determine over the raw ranges seen
//     are kept: the variance of the closed form's output at every point of the grid
//     {lo, middle, hi}^n of those ranges at most max_leverage times the noise's
//     (linear_stage_leverage(); when none is, the one of the smallest leverage is fitted); of
//     them, the simplest whose closed-form fit predicts
//     validation_blocks contiguous blocks of the rows (each from the others) within 0.5 % of the
//     best is fitted: a run whose axes barely move apart must not buy a coupling matrix that
//     only fits that run. The notes of the file say which, with the validation MSEs.
//  1b. Lead filter (model/training/lead_filter_fit.hpp), with lead_taps taps: per axis the
//     sensor's own low-pass is identified and an FIR filter on the raw rate designed, on every
//     training row, against the raw rate the linear stage's inverse gives for the reference (u
//     with K (u - b(T)) + q u^2 = reference): what the sensor would have output without its
//     low-pass lag. It undoes part of that lag (the stage is memoryless and cannot) under the
//     frequency- and step-response contracts lead_contracts and a white-noise gain of at most
//     lead_max_noise_gain, and is kept per axis only when it lowers a blocked validation's MSE
//     by min_residual_gain and meets every contract. lead_taps 1: none; none either on constant
//     rates only or on fewer rows than lead_fit_min_rows() (640 with 32 taps and 5 folds).
//  2. Trained envelope (model/trained_envelope.hpp): every axis' raw rate and the temperature,
//     over every training row; the temperature rate and the accelerations too when a residual
//     takes them.
//  3. Per axis, a residual ELM on what the lead filter and linear stage leave (reference -
//     linear). Its inputs are chosen from the candidates "axis a's raw rate with rate_taps delay
//     taps" (a in [0, n)), "the temperature" and "the temperature's rate of change" (both when
//     the training temperatures span min_temp_span_degC; the rate as o.temperature_rate
//     estimates it, model/temperature_rate.hpp) and "the acceleration along a" (a in [0, 3),
//     when every series has accelerations and a's span at least min_acc_span_g) by forward
//     selection: starting from none, add the candidate whose short search (selection_search)
//     gives the lowest hold-out MSE, while it lowers the best so far by min_residual_gain (the
//     temperature only after another input; with select_inputs false every candidate is
//     taken). A network on inputs that do not matter must spend neurons cancelling them: a random
//     hidden layer mixes every input into every neuron. With additive_residuals (the default)
//     each neuron sees one input group only (ElmSpec::input_group): the network is a sum of
//     one-input functions, which extrapolates to combinations the run never held together
//     (a rate step during a warm-up) as those errors add in the gyro. Then the paper's improved
//     activation, L, a, b, c by particle swarm on a hold-out split (model/training/elm_search.hpp),
//     output weights by least squares, then Ceres under a robust loss (model/training/refine.hpp).
//     Trained on at most max_residual_samples rows (subsampled evenly). The network is kept only
//     when its hold-out MSE is below (1 - min_residual_gain) times the linear stage's alone on the
//     same held-out rows, and so is its MSE in a blocked cross-validation (validation_blocks folds
//     of contiguous rows, each scored by a network of the found L, a, b, c trained on the others;
//     a row with an input outside the others' ranges, widened by 5 %, scored as the linear stage
//     alone, as the trained envelope has the gateway do):
//     the interleaved hold-out shares every condition of the run with the training rows, the
//     blocked one asks for conditions not seen. A network that only learns noise, or a
//     coincidence of the run (a rate met only at one temperature), is dropped: the axis is then
//     the linear stage.
//  4. trained_only_on_constant_rates: every training series' reference is constant on every axis.
//
// No residual network with fewer than 200 training rows (nothing to hold out), nor when the
// training rates are constant only (a network learns to output the training rates there: the
// illusion of docs/model.md).
// Delay lines: rows before a series' `begin` feed its taps; before its first row the taps repeat
// the first row, as GyroCompensator does at the start of a stream.
#pragma once

#include <array>
#include <cstddef>
#include <limits>
#include <optional>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "base/expected.hpp"
#include "model/model_file.hpp"
#include "model/training/elm_search.hpp"
#include "model/training/lead_filter_fit.hpp"
#include "model/training/linear_stage_fit.hpp"
#include "model/training/refine.hpp"

namespace gyrogate::model::training {

// One recording of a gyro: axes [0, n) of raw_dps and reference_dps, all of the same length;
// temp_degC of that length, or empty (no temperature); acc_g the accelerometer's three axes of
// that length [g] (model/sensor_context.hpp), or all three empty (none). Rows [begin, end)
// train.
struct GyroSeries {
  std::array<std::span<const double>, LinearStage::kMaxAxes> raw_dps;
  std::array<std::span<const double>, LinearStage::kMaxAxes> reference_dps;
  std::span<const double> temp_degC;
  std::array<std::span<const double>, 3> acc_g;
  std::size_t begin = 0;
  std::size_t end = std::numeric_limits<std::size_t>::max();  // clamped to the length
};

struct GyroTrainOptions {
  int axes = 3;                     // n in [1, 3]
  std::optional<int> bias_degree;   // nullopt: from the temperature span (above)
  double min_temp_span_degC = 2.0;  // for the automatic degree and K(T)
  // The scale's temperature slope K(T) (model/linear_stage.hpp g): nullopt: tried when the
  // temperatures span min_temp_span_degC and the stage has a scale, kept when determined and
  // it lowers the blocked validation MSE by more than 0.5 % (above); true / false: fitted or
  // not.
  std::optional<bool> scale_temperature;
  // The acceleration sensitivity H (model/linear_stage.hpp): nullopt: tried, after K(T), on
  // the accelerometer axes that span min_acc_span_g when every series has accelerations, and
  // kept when it lowers the blocked validation MSE by more than 0.5 %; true / false: fitted on
  // those axes or not.
  std::optional<bool> acceleration_sensitivity;
  LinearFitOptions linear;  // its bias_degree, scale_temperature and acceleration are replaced
  double max_linear_reference_step_dps = 0.005;  // a steady row's reference change per sample
  std::size_t max_linear_samples = 20'000;       // >= 10
  int lead_taps = 32;                            // in [1, 32]; 1: no lead filter
  double lead_max_noise_gain = 1.0;              // LeadFitOptions::max_noise_gain, >= 1
  ResponseContracts lead_contracts;              // the lead filter's (LeadFitOptions::contracts)
  double sample_rate_hz = 2000.0;                // the series' sample rate, > 0
  bool residuals = true;                         // false: the linear stage alone
  int rate_taps = 1;                             // taps of every axis' raw rate, in [1, 16]
  bool acceleration_inputs = true;     // offer the accelerations (when the series have them)
  double min_acc_span_g = 0.2;         // an acceleration axis offered when it spans this, >= 0
  bool temperature_rate_input = true;  // offer the temperature rate (when the temperature varies)
  // Residual networks as sums of functions of one input each (ElmSpec::input_group: each axis'
  // rate taps, the temperature, its rate, each acceleration); false: every neuron sees every
  // input (the paper's network).
  bool additive_residuals = true;
  double temperature_rate_time_constant_s = 2.0;  // TemperatureRateFilter::time_constant_s
  ElmSearchOptions search = default_search();     // fitness must be kHoldout
  bool select_inputs = true;
  ElmSearchOptions selection_search = default_selection_search();  // hold-out fitness too
  RefineOptions refine;                                            // Huber, scale from the MAD
  std::size_t max_residual_samples = 6'000;                        // >= 50
  double min_residual_gain = 0.02;                                 // in [0, 1)
  double max_leverage = 0.1;       // of a linear-stage structure over the ranges seen (above), > 0
  int validation_blocks = 5;       // folds of the blocked validation, in [2, 100]
  std::string method = "ours-v2";  // recorded in the model file

  // The paper's box, hold-out fitness, swarm 20, 30 iterations.
  static ElmSearchOptions default_search();
  // The same box, swarm 10, 4 iterations: enough to rank input sets.
  static ElmSearchOptions default_selection_search();
  [[nodiscard]] Status validate() const;
};

struct AxisResidualReport {
  bool kept = false;
  ResidualInputs inputs;  // the selected inputs (the network's, when kept)
  // Hold-out MSE of the short search at each step of the forward selection, with the input
  // added at that step ("x", "T", "dT/dt", "acc_y", ...).
  std::vector<std::pair<std::string, double>> selection_steps;
  ElmSearchResult search;
  std::optional<RefineSummary> refine;
  double linear_holdout_mse_dps2 = 0.0;  // the linear stage alone on the held-out rows
  double blocked_mse_dps2 = 0.0;         // blocked cross-validation of the searched network
  double linear_blocked_mse_dps2 = 0.0;  // the linear stage alone on the same rows
  std::size_t samples = 0;               // rows the network trained on
};

struct GyroTrainReport {
  GyroModelFile file;  // axis_names "x", "y", "z" (the first n)
  LinearFitResult linear;
  std::optional<LeadFitResult> lead;  // when lead_taps > 1
  std::array<std::optional<AxisResidualReport>, LinearStage::kMaxAxes> residual;
  // Of the whole model (through GyroCompensator) on every training row, per axis.
  std::array<ErrorStats, LinearStage::kMaxAxes> training_error{};
  // The lead filter and linear stage alone (no residual).
  std::array<ErrorStats, LinearStage::kMaxAxes> linear_training_error{};
};

// Errors name the series and what is wrong (lengths, missing temperature in one series but not
// another, non-finite values, no training row), or the stage that failed ("linear stage: ...",
// "axis y residual: ...").
[[nodiscard]] Expected<GyroTrainReport> train_gyro_model(std::span<const GyroSeries> series,
                                                         const GyroTrainOptions& options,
                                                         const PsoBatchEvaluator& evaluator = {});

}  // namespace gyrogate::model::training
