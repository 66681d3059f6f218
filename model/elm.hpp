// Extreme learning machine (Huang et al.) with the paper's activation choices.
//
//   y = denorm( bias_out + sum_i beta_i g(w_i . x_norm + b_i) ),  x_norm = (x - offset) / scale
//
// The hidden layer (w_i, b_i) is drawn once from a seeded generator (w ~ U[-1,1], b ~ U[0,1], as
// in Huang's ELM) and never trained. Neuron i always gets the i-th draw of the generator, so for
// one seed a model with L neurons shares its first neurons with every larger model: the particle
// swarm search over L compares nested networks, not unrelated random ones.
//
// Inputs and targets are mapped to [-1, 1] by the training set's range (MATLAB's mapminmax, as
// ELM users do); the mapping is stored in the model. The output layer has a bias term
// (bias_out) unless ElmSpec::output_bias (model/training/elm_training.hpp) is false: without it a
// one-neuron network cannot map three turntable rates onto themselves (a sigmoid is one-signed),
// and the paper's L = 1 result is only reachable with it.
//
// Output weights: the least-squares problem min ||A s - T|| with A = [H 1] is solved through its
// normal equations A'A s = A'T (A'A is (L+1) x (L+1), formed in one blocked pass over the data).
//  - ridge == 0: Eigen's complete orthogonal decomposition of A'A, which is rank-revealing and
//    returns the minimum-norm solution pinv(A'A) A'T = pinv(A) T, the paper's beta = pinv(H) T.
//    Directions of A whose singular value is below about 1e-7 of the largest are treated as
//    absent instead of being given weights of 1e10 (Huang's U[-1,1] weights make neurons nearly
//    collinear; three constant-rate recordings give three clusters of inputs): the solution is
//    the pseudo-inverse of the numerically resolvable part of H.
//  - ridge > 0: LDLT of A'A + ridge I (the bias unpenalised), positive definite by construction.
// Forming A'A costs N (L+1)^2 / 2 multiply-adds, four to eight times less than a Householder QR
// of A, which matters because the particle swarm fits 2000 networks per search.
#pragma once

#include <cstdint>
#include <span>

#include <Eigen/Core>

#include "base/expected.hpp"
#include "model/activation.hpp"
#include "model/input_layout.hpp"

namespace gyrogate::model {

// Hidden-layer outputs, one row per sample, one column per neuron (column-major: the normal
// equations take dot products of columns).
using HiddenMatrix = Eigen::MatrixXd;

// Affine map of each input column and of the target onto [-1, 1]. A constant column keeps
// scale 1 (it is only centred), so no division by zero can occur.
struct Normalisation {
  Eigen::VectorXd input_offset;  // per input
  Eigen::VectorXd input_scale;   // per input, > 0
  double target_offset = 0.0;
  double target_scale = 1.0;  // > 0
};

// The normalisation of one sample's inputs, the one copy of it on the per-sample path (ElmModel
// and the AxisCompensatorPack): x[j] = (taps[j] - offset[j]) / scale[j] for the delay line's taps
// (model/delay_line.hpp), then the same for the sensor temperature [degC] at index taps.size()
// when `temperature`. offset and scale hold taps.size() (+ 1 with temperature) entries, x room
// for as many. Allocation-free.
inline void normalise_inputs(std::span<const double> taps, bool temperature, double temp_degC,
                             const double* offset, const double* scale, double* x) noexcept {
  const std::size_t k = taps.size();
  for (std::size_t j = 0; j < k; ++j) x[j] = (taps[j] - offset[j]) / scale[j];
  if (temperature) x[k] = (temp_degC - offset[k]) / scale[k];
}

// A trained network: everything needed to reproduce its output. Immutable once trained; every
// member function is const and safe to call from several threads at once.
struct ElmModel {
  static constexpr int kMaxHiddenNeurons = 256;

  InputLayout layout;
  Activation activation;
  Normalisation normalisation;
  Eigen::MatrixXd input_weights;   // L x layout.dimension()
  Eigen::VectorXd hidden_biases;   // L
  Eigen::VectorXd output_weights;  // L, in normalised target units
  double output_bias = 0.0;        // normalised target units; 0 when !has_output_bias
  bool has_output_bias = true;
  bool residual = false;  // output = first input + network (see ElmSpec::residual,
                          // model/training/elm_training.hpp)
  std::uint64_t seed = 0;
  double ridge = 0.0;

  [[nodiscard]] int hidden_neurons() const { return static_cast<int>(output_weights.size()); }

  // Pre-activations w_i . x_norm + b_i: N x L, for inputs of N x layout.dimension() [deg/s, degC].
  [[nodiscard]] HiddenMatrix pre_activations(const Eigen::MatrixXd& inputs) const;
  // Rates [deg/s] for N rows of inputs, vectorised over the rows. Agrees with predict_one to
  // rounding: both use the same activation, but sum the neurons in a different order (the error
  // is of the order of 1e-16 times the sum of |output weights|). The AxisCompensator, and so the
  // gateway and every evaluation in calib/, use predict_one.
  [[nodiscard]] Eigen::VectorXd predict(const Eigen::MatrixXd& inputs) const;
  // One sample, allocation-free: inputs.size() must equal layout.dimension() (checked by assert).
  [[nodiscard]] double predict_one(std::span<const double> inputs) const;
  // The same with the delay taps (layout.delay_taps of them, newest first, as a DelayLine gives
  // them) and the temperature [degC] (read only when layout.temperature) apart.
  [[nodiscard]] double predict_one(std::span<const double> taps, double temp_degC) const;

  // Shapes consistent, values finite, scales positive, L within bounds.
  [[nodiscard]] Status validate() const;
};

// The hidden layer H (N x L) of `model` for inputs (N x d), under `activation`.
[[nodiscard]] HiddenMatrix hidden_layer(const ElmModel& model, const Eigen::MatrixXd& inputs);

}  // namespace gyrogate::model
