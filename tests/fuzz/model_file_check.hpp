// The invariants of the model_file fuzz target, shared with tests/protocol/fuzz_regressions.
//
// Input: any text, given to model::parse_any_model_file() (both schemas). A schema-1 file, when
// accepted:
// - to_json() -> parse_axis_model_file() gives the same model, bit for bit (every double compared
// by
//   its bits), and to_json() of that is the same text;
// - every ElmModel passes validate(), and predict_one() of finite inputs (zeros, the input
//   offsets, +-1e3, +-1e300) does not crash. ElmModel::validate() does not bound the output:
//   finite parameters can still overflow (output weights of 1e308). The activation is bounded
//   by |c| for any pre-activation (NaN and infinities are clamped), so the output is finite
//   whenever |target_scale| * (sum |output_weights| * |c| + |output_bias|) + |target_offset|
//   (+ |input| when residual) is, with a margin for rounding: then predict_one() must be finite
//   and predict() must agree with it to rounding (elm.hpp: they sum in different orders).
// A rejection must carry a message.
//
// Pure: no I/O, no global state. Returns std::nullopt when every invariant holds, else what
// failed.
#pragma once

#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "model/any_model_file.hpp"
#include "model/elm.hpp"
#include "model/gyro_compensator.hpp"
#include "model/model_file.hpp"

namespace gyrogate::fuzz {
namespace model_file_detail {

inline bool same_bits(double a, double b) {
  return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b);
}

template <typename Derived>
bool same_bits(const Eigen::DenseBase<Derived>& a, const Eigen::DenseBase<Derived>& b) {
  if (a.rows() != b.rows() || a.cols() != b.cols()) return false;
  for (Eigen::Index i = 0; i < a.rows(); ++i) {
    for (Eigen::Index j = 0; j < a.cols(); ++j) {
      if (!same_bits(a(i, j), b(i, j))) return false;
    }
  }
  return true;
}

inline bool same_elm(const model::ElmModel& a, const model::ElmModel& b) {
  return a.layout == b.layout && a.activation.kind == b.activation.kind &&
         same_bits(a.activation.a, b.activation.a) && same_bits(a.activation.b, b.activation.b) &&
         same_bits(a.activation.c, b.activation.c) &&
         same_bits(a.normalisation.input_offset, b.normalisation.input_offset) &&
         same_bits(a.normalisation.input_scale, b.normalisation.input_scale) &&
         same_bits(a.normalisation.target_offset, b.normalisation.target_offset) &&
         same_bits(a.normalisation.target_scale, b.normalisation.target_scale) &&
         same_bits(a.input_weights, b.input_weights) &&
         same_bits(a.hidden_biases, b.hidden_biases) &&
         same_bits(a.output_weights, b.output_weights) && same_bits(a.output_bias, b.output_bias) &&
         a.has_output_bias == b.has_output_bias && a.residual == b.residual && a.seed == b.seed &&
         same_bits(a.ridge, b.ridge);
}

inline bool same_training(const model::TrainingSummary& a, const model::TrainingSummary& b) {
  if (a.convergence_mse_dps2.size() != b.convergence_mse_dps2.size()) return false;
  for (std::size_t i = 0; i < a.convergence_mse_dps2.size(); ++i) {
    if (!same_bits(a.convergence_mse_dps2[i], b.convergence_mse_dps2[i])) return false;
  }
  return a.method == b.method && a.samples == b.samples && same_bits(a.mse_dps2, b.mse_dps2) &&
         same_bits(a.mae_dps, b.mae_dps) && same_bits(a.fitness_mse_dps2, b.fitness_mse_dps2) &&
         a.notes == b.notes;
}

inline bool same_file(const model::AxisModelFile& a, const model::AxisModelFile& b) {
  if (a.axes.size() != b.axes.size()) return false;
  for (std::size_t i = 0; i < a.axes.size(); ++i) {
    const model::AxisModel& x = a.axes[i];
    const model::AxisModel& y = b.axes[i];
    if (x.axis != y.axis || x.elm.has_value() != y.elm.has_value()) return false;
    if (x.elm && !same_elm(*x.elm, *y.elm)) return false;
    if (!same_training(x.training, y.training)) return false;
  }
  return true;
}

// An upper bound of |output| for `input0` as the first input (see the top of this file).
inline double output_bound(const model::ElmModel& m, double input0) {
  const double hidden =
      m.output_weights.cwiseAbs().sum() * std::abs(m.activation.c) + std::abs(m.output_bias);
  return std::abs(m.normalisation.target_scale) * hidden + std::abs(m.normalisation.target_offset) +
         (m.residual ? std::abs(input0) : 0.0);
}

inline std::optional<std::string> check_predictions(const model::ElmModel& m,
                                                    const std::string& axis) {
  const Eigen::Index d = m.layout.dimension();
  std::vector<Eigen::VectorXd> inputs;
  inputs.push_back(Eigen::VectorXd::Zero(d));
  inputs.push_back(m.normalisation.input_offset);
  for (const double v : {1e3, -1e3, 1e300, -1e300})
    inputs.push_back(Eigen::VectorXd::Constant(d, v));
  Eigen::MatrixXd rows(static_cast<Eigen::Index>(inputs.size()), d);
  for (std::size_t i = 0; i < inputs.size(); ++i) {
    rows.row(static_cast<Eigen::Index>(i)) = inputs[i].transpose();
  }
  const Eigen::VectorXd batch = m.predict(rows);
  // Rounding of up to 256 terms and a few ulp of the activation, far below this.
  constexpr double kRelativeTolerance = 1e-9;
  constexpr double kMaxBound = std::numeric_limits<double>::max() / 16;
  for (std::size_t i = 0; i < inputs.size(); ++i) {
    const double one =
        m.predict_one(std::span<const double>(inputs[i].data(), static_cast<std::size_t>(d)));
    const double bound = output_bound(m, inputs[i](0));
    if (!(bound <= kMaxBound)) continue;  // may overflow: only "no crash" is promised
    const std::string at = axis + ": input " + std::to_string(inputs[i](0));
    if (!std::isfinite(one))
      return at + ": predict_one() is not finite with output bound " + std::to_string(bound);
    const double diff = std::abs(one - batch(static_cast<Eigen::Index>(i)));
    if (!(diff <= kRelativeTolerance * bound)) {
      return at + ": predict() " + std::to_string(batch(static_cast<Eigen::Index>(i))) +
             " and predict_one() " + std::to_string(one) + " disagree (bound " +
             std::to_string(bound) + ")";
    }
  }
  return std::nullopt;
}

}  // namespace model_file_detail

// Schema 2: the text round-trips (to_json() of the parsed file parses to a file with the same
// text: the writer prints every double in its shortest round-trip form, so equal text is equal
// bits), the model validates, and evaluate() through GyroCompensator of finite samples inside and
// outside the envelope does not crash.
inline std::optional<std::string> check_gyro_model_file(const model::GyroModelFile& file) {
  const std::string json = model::to_json(file);
  const Expected<model::GyroModelFile> again = model::parse_gyro_model_file(json);
  if (!again.ok()) return "schema 2: to_json() output does not parse: " + again.error().message();
  if (model::to_json(again.value()) != json)
    return std::string("schema 2: to_json() is not stable");
  if (const Status s = file.model.validate(); !s.ok()) {
    return "schema 2: accepted a model that fails validate(): " + s.error().message();
  }
  model::GyroCompensator c(std::make_shared<const model::GyroModel>(file.model));
  const model::TrainedEnvelope& e = file.model.envelope;
  for (const double v : {0.0, 1e3, -1e300}) {
    const std::array<double, 3> raw = {e.rate_range_dps[0].lo + v, e.rate_range_dps[1].lo,
                                       e.rate_range_dps[2].lo};
    model::SensorContext ctx{e.temp_range_degC.lo, 0.0, {}, true};
    for (std::size_t a = 0; a < 3; ++a) ctx.acc_g[a] = e.acc_range_g[a].lo;
    (void)c.correct(raw, ctx);
  }
  return std::nullopt;
}

inline std::optional<std::string> check_model_file(std::span<const std::uint8_t> input) {
  using namespace model_file_detail;
  const std::string_view text(reinterpret_cast<const char*>(input.data()), input.size());
  const Expected<model::AnyModelFile> any = model::parse_any_model_file(text);
  if (!any.ok()) {
    if (any.error().what.empty()) return "a rejection without a message at " + any.error().where;
    return std::nullopt;
  }
  if (any.value().gyro) return check_gyro_model_file(*any.value().gyro);
  const model::AxisModelFile& file = *any.value().per_axis;
  const std::string json = model::to_json(file);
  const Expected<model::AxisModelFile> again = model::parse_axis_model_file(json);
  if (!again.ok()) return "to_json() output does not parse: " + again.error().message();
  if (!same_file(file, again.value())) return std::string("to_json() -> parse changed the model");
  if (model::to_json(again.value()) != json) return std::string("to_json() is not stable");
  for (const model::AxisModel& axis : file.axes) {
    if (!axis.elm) continue;
    if (const Status s = axis.elm->validate(); !s.ok()) {
      return "axis " + axis.axis +
             ": accepted a model that fails validate(): " + s.error().message();
    }
    if (auto e = check_predictions(*axis.elm, "axis " + axis.axis)) return e;
  }
  return std::nullopt;
}

}  // namespace gyrogate::fuzz
