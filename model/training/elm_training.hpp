// Training an extreme learning machine (model/elm.hpp describes the network and how its output
// weights are solved): the hidden layer drawn from a seed, the normalisation fitted to the
// training set, the output layer solved in closed form. Part of the training library (what
// gyrocal links); the daemon only applies trained models.
#pragma once

#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "base/expected.hpp"
#include "model/activation.hpp"
#include "model/elm.hpp"
#include "model/input_layout.hpp"
#include "model/training/dataset.hpp"

namespace gyrogate::model::training {

struct ElmSpec {
  static constexpr int kMaxHiddenNeurons = ElmModel::kMaxHiddenNeurons;

  int hidden_neurons = 10;  // L in [1, kMaxHiddenNeurons]
  Activation activation;
  std::uint64_t seed = 1;
  double ridge = 0.0;  // >= 0, in normalised target units
  bool output_bias = true;
  // Learn the correction (reference - raw rate, the first input) instead of the reference rate:
  // y = raw + net(x). The paper learns the rate. The network then only models the gyro's error,
  // whose range is small and is what the normalisation maps onto [-1, 1]. Neither form is safe
  // beyond the rates and motions its training data covered (see calib/evaluation/experiment.hpp).
  bool residual = false;
  // An additive hidden layer: input_group[j] is input j's group (0 .. G-1, every group used), and
  // neuron i sees the inputs of group i mod G only (its other input weights are 0), so the
  // network is a sum of functions of one group each. Empty: every neuron sees every input (the
  // paper's network). The weights drawn are the same either way (then zeroed), so the first
  // group's neurons of an additive network are a full network's with the other weights removed.
  // A network whose inputs come from a calibration run that visits its conditions one at a time
  // (rate steps at one temperature, thermal ramps at rest) has not seen them together; a sum of
  // one-group functions extrapolates to their combinations as the physics of those errors does
  // (docs/model.md), where a full network may not.
  std::vector<int> input_group;

  [[nodiscard]] Status validate() const;
};

// Affine map of each input column of `data` and of its target (with `residual`, of reference -
// first input) onto [-1, 1].
[[nodiscard]] Normalisation fit_normalisation(const Dataset& data, bool residual);

// The dataset's targets as `model`'s network sees them: normalised, and corrections when
// model.residual.
[[nodiscard]] Eigen::VectorXd network_targets(const ElmModel& model, const Dataset& data);

// Draws the hidden layer, fits the normalisation and solves the output weights on `data`.
[[nodiscard]] Expected<ElmModel> train_elm(const Dataset& data, const InputLayout& layout,
                                           const ElmSpec& spec);

// train_elm, plus the model's training-set MSE [(deg/s)^2] from the hidden layer it already
// computed (the particle swarm's fast path).
struct ElmFit {
  ElmModel model;
  double training_mse = 0.0;
};
[[nodiscard]] Expected<ElmFit> fit_elm(const Dataset& data, const InputLayout& layout,
                                       const ElmSpec& spec);

// Closed-form output weights for a fixed hidden layer H (N x L) and targets (normalised).
// Returns L weights, then the bias when `output_bias` (size L + 1).
[[nodiscard]] Eigen::VectorXd solve_output_layer(const HiddenMatrix& hidden,
                                                 const Eigen::VectorXd& targets, double ridge,
                                                 bool output_bias);

// Mean squared and mean absolute error of predictions against targets.
struct ErrorStats {
  double mse = 0.0;
  double mae = 0.0;
};
[[nodiscard]] ErrorStats error_stats(const Eigen::VectorXd& predicted,
                                     const Eigen::VectorXd& targets);

}  // namespace gyrogate::model::training
