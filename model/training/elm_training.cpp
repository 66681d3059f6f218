#include "model/training/elm_training.hpp"

#include <cmath>
#include <string>
#include <utility>

#include <Eigen/Cholesky>
#include <Eigen/QR>

#include "model/training/normal_equations.hpp"
#include "model/training/random.hpp"

namespace gyrogate::model::training {

Status ElmSpec::validate() const {
  if (hidden_neurons < 1 || hidden_neurons > kMaxHiddenNeurons) {
    return Error{"hidden_neurons", "must be in [1, " + std::to_string(kMaxHiddenNeurons) +
                                       "], got " + std::to_string(hidden_neurons)};
  }
  if (!std::isfinite(activation.a) || !std::isfinite(activation.b) ||
      !std::isfinite(activation.c)) {
    return Error{"activation", "a, b and c must be finite"};
  }
  if (!(ridge >= 0.0) || !std::isfinite(ridge)) {
    return Error{"ridge", "must be finite and >= 0, got " + std::to_string(ridge)};
  }
  return Done{};
}

Normalisation fit_normalisation(const Dataset& data, bool residual) {
  Normalisation n;
  const Eigen::Index d = data.inputs.cols();
  n.input_offset.resize(d);
  n.input_scale.resize(d);
  for (Eigen::Index j = 0; j < d; ++j) {
    const double lo = data.inputs.col(j).minCoeff();
    const double hi = data.inputs.col(j).maxCoeff();
    n.input_offset(j) = 0.5 * (hi + lo);
    n.input_scale(j) = hi > lo ? 0.5 * (hi - lo) : 1.0;
  }
  if (data.targets.size() > 0) {
    const Eigen::VectorXd t =
        residual ? Eigen::VectorXd(data.targets - data.inputs.col(0)) : data.targets;
    const double lo = t.minCoeff();
    const double hi = t.maxCoeff();
    n.target_offset = 0.5 * (hi + lo);
    n.target_scale = hi > lo ? 0.5 * (hi - lo) : 1.0;
  }
  return n;
}

Eigen::VectorXd network_targets(const ElmModel& model, const Dataset& data) {
  Eigen::ArrayXd t = data.targets.array();
  if (model.residual) t -= data.inputs.col(0).array();
  return ((t - model.normalisation.target_offset) / model.normalisation.target_scale).matrix();
}

Eigen::VectorXd solve_output_layer(const HiddenMatrix& hidden, const Eigen::VectorXd& targets,
                                   double ridge, bool output_bias) {
  const Eigen::Index l = hidden.cols();
  const Eigen::Index cols = l + (output_bias ? 1 : 0);
  Eigen::MatrixXd gram(cols, cols);
  Eigen::VectorXd rhs(cols);
  accumulate_normal_equations(hidden.data(), static_cast<std::size_t>(hidden.rows()),
                              static_cast<std::size_t>(l), targets.data(), output_bias, gram.data(),
                              rhs.data());
  if (ridge == 0.0) {
    return Eigen::CompleteOrthogonalDecomposition<Eigen::MatrixXd>(gram).solve(rhs);
  }
  gram.topLeftCorner(l, l).diagonal().array() += ridge;
  return gram.ldlt().solve(rhs);
}

Expected<ElmFit> fit_elm(const Dataset& data, const InputLayout& layout, const ElmSpec& spec) {
  if (auto s = spec.validate(); !s) return s.error();
  if (auto s = layout.validate(); !s) return s.error();
  if (data.inputs.cols() != layout.dimension()) {
    return Error{"dataset", "has " + std::to_string(data.inputs.cols()) +
                                " inputs per sample, the layout needs " +
                                std::to_string(layout.dimension())};
  }
  if (data.size() == 0 || data.targets.size() != data.size()) {
    return Error{"dataset", "needs at least one sample with a target"};
  }
  ElmFit fit;
  ElmModel& m = fit.model;
  m.layout = layout;
  m.activation = spec.activation;
  if (spec.activation.kind == ActivationKind::kSigmoid) m.activation = Activation::sigmoid();
  m.seed = spec.seed;
  m.ridge = spec.ridge;
  m.has_output_bias = spec.output_bias;
  m.residual = spec.residual;
  m.normalisation = fit_normalisation(data, spec.residual);

  const int l = spec.hidden_neurons;
  const int d = layout.dimension();
  m.input_weights.resize(l, d);
  m.hidden_biases.resize(l);
  Random rng(spec.seed);
  int groups = 0;
  for (const int g : spec.input_group) groups = std::max(groups, g + 1);
  if (!spec.input_group.empty() && static_cast<int>(spec.input_group.size()) != d) {
    return Error{"input_group", "must have one entry per input (" + std::to_string(d) + "), has " +
                                    std::to_string(spec.input_group.size())};
  }
  for (int i = 0; i < l; ++i) {  // neuron by neuron: the first i neurons never depend on L
    for (int j = 0; j < d; ++j) {
      const double w = rng.uniform(-1.0, 1.0);
      const bool sees = groups == 0 || spec.input_group[static_cast<std::size_t>(j)] == i % groups;
      m.input_weights(i, j) = sees ? w : 0.0;
    }
    m.hidden_biases(i) = rng.uniform(0.0, 1.0);
  }
  const Eigen::VectorXd t = network_targets(m, data);
  const HiddenMatrix h = hidden_layer(m, data.inputs);
  const Eigen::VectorXd solution = solve_output_layer(h, t, spec.ridge, spec.output_bias);
  m.output_weights = solution.head(l);
  m.output_bias = spec.output_bias ? solution(l) : 0.0;
  if (auto s = m.validate(); !s) {
    return Error{"training", "produced an invalid model (" + s.error().message() + ")"};
  }
  Eigen::VectorXd residual = h * m.output_weights - t;
  residual.array() += m.output_bias;
  fit.training_mse = residual.squaredNorm() / static_cast<double>(residual.size()) *
                     m.normalisation.target_scale * m.normalisation.target_scale;
  return fit;
}

Expected<ElmModel> train_elm(const Dataset& data, const InputLayout& layout, const ElmSpec& spec) {
  auto fit = fit_elm(data, layout, spec);
  if (!fit) return fit.error();
  return std::move(fit.value().model);
}

ErrorStats error_stats(const Eigen::VectorXd& predicted, const Eigen::VectorXd& targets) {
  const Eigen::ArrayXd e = predicted.array() - targets.array();
  const double n = static_cast<double>(e.size());
  return {e.square().sum() / n, e.abs().sum() / n};
}

}  // namespace gyrogate::model::training
