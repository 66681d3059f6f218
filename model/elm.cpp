#include "model/elm.hpp"

#include <algorithm>
#include <array>
#include <cassert>
#include <cmath>
#include <string>

#include "model/elm_kernel.hpp"

namespace gyrogate::model {

HiddenMatrix ElmModel::pre_activations(const Eigen::MatrixXd& inputs) const {
  // One rank-1 update per input: d is small (1 to 65), and a general matrix product would spend
  // more time packing its operands than multiplying.
  HiddenMatrix z(inputs.rows(), input_weights.rows());
  z.rowwise() = hidden_biases.transpose();
  for (Eigen::Index j = 0; j < inputs.cols(); ++j) {
    const Eigen::VectorXd x =
        (inputs.col(j).array() - normalisation.input_offset(j)) / normalisation.input_scale(j);
    z.noalias() += x * input_weights.col(j).transpose();
  }
  return z;
}

HiddenMatrix hidden_layer(const ElmModel& model, const Eigen::MatrixXd& inputs) {
  HiddenMatrix h = model.pre_activations(inputs);
  activate_in_place(model.activation,
                    std::span<double>(h.data(), static_cast<std::size_t>(h.size())));
  return h;
}

Eigen::VectorXd ElmModel::predict(const Eigen::MatrixXd& inputs) const {
  Eigen::VectorXd y = hidden_layer(*this, inputs) * output_weights;
  y.array() += output_bias;
  y = (y.array() * normalisation.target_scale + normalisation.target_offset).matrix();
  if (residual) y += inputs.col(0);
  return y;
}

double ElmModel::predict_one(std::span<const double> inputs) const {
  assert(static_cast<int>(inputs.size()) == layout.dimension());
  const auto k = static_cast<std::size_t>(layout.delay_taps);
  return predict_one(inputs.first(k), layout.temperature ? inputs[k] : 0.0);
}

double ElmModel::predict_one(std::span<const double> taps, double temp_degC) const {
  assert(static_cast<int>(taps.size()) == layout.delay_taps);
  double x[InputLayout::max_dimension()];  // stack: no heap allocation on this path
  normalise_inputs(taps, layout.temperature, temp_degC, normalisation.input_offset.data(),
                   normalisation.input_scale.data(), x);
  const double y = elm_output(input_weights.data(), hidden_biases.data(), output_weights.data(),
                              static_cast<std::size_t>(output_weights.size()), x,
                              static_cast<std::size_t>(layout.dimension()), activation) +
                   output_bias;
  return y * normalisation.target_scale + normalisation.target_offset + (residual ? taps[0] : 0.0);
}

Status ElmModel::validate() const {
  if (auto s = layout.validate(); !s) return Error{"input." + s.error().where, s.error().what};
  const Eigen::Index d = layout.dimension();
  const Eigen::Index l = output_weights.size();
  if (l < 1 || l > kMaxHiddenNeurons) {
    return Error{"output_weights", "needs 1 to " + std::to_string(kMaxHiddenNeurons) +
                                       " entries, got " + std::to_string(l)};
  }
  if (input_weights.rows() != l || input_weights.cols() != d) {
    return Error{"input_weights", "must be " + std::to_string(l) + " x " + std::to_string(d) +
                                      ", got " + std::to_string(input_weights.rows()) + " x " +
                                      std::to_string(input_weights.cols())};
  }
  if (hidden_biases.size() != l) {
    return Error{"hidden_biases", "must have " + std::to_string(l) + " entries, got " +
                                      std::to_string(hidden_biases.size())};
  }
  if (normalisation.input_offset.size() != d || normalisation.input_scale.size() != d) {
    return Error{"normalisation", "needs " + std::to_string(d) + " input offsets and scales"};
  }
  if (!input_weights.allFinite()) return Error{"input_weights", "not all finite"};
  if (!hidden_biases.allFinite()) return Error{"hidden_biases", "not all finite"};
  if (!output_weights.allFinite()) return Error{"output_weights", "not all finite"};
  if (!std::isfinite(output_bias)) return Error{"output_bias", "not finite"};
  if (!has_output_bias && output_bias != 0.0) {
    return Error{"output_bias", "must be 0 in a model without output bias"};
  }
  if (!normalisation.input_offset.allFinite()) {
    return Error{"normalisation.input_offset", "not all finite"};
  }
  if (!normalisation.input_scale.allFinite() || (normalisation.input_scale.array() <= 0).any()) {
    return Error{"normalisation.input_scale", "must be finite and > 0"};
  }
  if (!std::isfinite(normalisation.target_offset)) {
    return Error{"normalisation.target_offset", "not finite"};
  }
  if (!std::isfinite(normalisation.target_scale) || normalisation.target_scale <= 0) {
    return Error{"normalisation.target_scale", "must be finite and > 0"};
  }
  if (!std::isfinite(activation.a) || !std::isfinite(activation.b) ||
      !std::isfinite(activation.c)) {
    return Error{"activation", "a, b and c must be finite"};
  }
  if (activation.kind == ActivationKind::kSigmoid &&
      (activation.a != 1.0 || activation.b != 0.0 || activation.c != 1.0)) {
    return Error{"activation", "the sigmoid has a = 1, b = 0, c = 1"};
  }
  if (!std::isfinite(ridge) || ridge < 0) return Error{"ridge", "must be finite and >= 0"};
  return Done{};
}

}  // namespace gyrogate::model
