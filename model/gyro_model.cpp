#include "model/gyro_model.hpp"

#include <algorithm>
#include <string>

namespace gyrogate::model {

int GyroModel::history_rows() const {
  int rows = lead.taps;
  for (const auto& r : residual) {
    if (r) rows = std::max(rows, r->inputs.max_taps());
  }
  return rows;
}

bool GyroModel::needs_acceleration() const {
  return std::any_of(residual.begin(), residual.end(),
                     [](const auto& r) { return r && r->inputs.needs_acceleration(); });
}

bool GyroModel::needs_temperature_rate() const {
  return std::any_of(residual.begin(), residual.end(),
                     [](const auto& r) { return r && r->inputs.temperature_rate; });
}

GyroOutput GyroModel::evaluate(std::span<const std::array<double, kMaxAxes>> history,
                               const SensorContext& context) const noexcept {
  const double temp_degC = context.temp_degC;
  const std::span<const double, kMaxAxes> now(history[0]);
  GyroOutput out;
  if (lead.is_identity()) {
    out.rate_dps = linear.evaluate(now, temp_degC);
  } else {
    const std::array<double, kMaxAxes> deconvolved = lead.apply(history);
    out.rate_dps = linear.evaluate(deconvolved, temp_degC);
  }
  if (context.has_acc && linear.uses_acceleration())
    linear.add_acceleration(context.acc_g, out.rate_dps);
  out.in_envelope = envelope.contains(now, context) && (context.has_acc || !needs_acceleration());
  if (!out.in_envelope) return out;
  double x[ResidualInputs::kMaxDimension];  // stack: no heap allocation on this path
  for (int i = 0; i < linear.axes; ++i) {
    const auto& r = residual[static_cast<std::size_t>(i)];
    if (!r) continue;
    const std::span<double> inputs(x, static_cast<std::size_t>(r->inputs.dimension()));
    r->inputs.gather(history, context, inputs);
    out.rate_dps[static_cast<std::size_t>(i)] += r->elm.predict_one(inputs);
  }
  return out;
}

Status GyroModel::validate() const {
  if (auto s = linear.validate(); !s) return Error{"linear." + s.error().where, s.error().what};
  if (auto s = envelope.validate(); !s) {
    return Error{"envelope." + s.error().where, s.error().what};
  }
  if (auto s = lead.validate(); !s) return Error{"lead." + s.error().where, s.error().what};
  if (!lead.is_identity() && lead.axes != linear.axes) {
    return Error{"lead.axes", "must equal the linear stage's axes (" + std::to_string(linear.axes) +
                                  "), got " + std::to_string(lead.axes)};
  }
  if (envelope.axes != linear.axes) {
    return Error{"envelope.axes", "must equal the linear stage's axes (" +
                                      std::to_string(linear.axes) + "), got " +
                                      std::to_string(envelope.axes)};
  }
  if (needs_temperature_rate()) {
    if (auto s = temperature_rate.validate(); !s) {
      return Error{"temperature_rate." + s.error().where, s.error().what};
    }
  }
  if (needs_acceleration() && !envelope.has_acceleration) {
    return Error{"envelope.acceleration", "must be recorded when a residual takes an acceleration"};
  }
  if (needs_temperature_rate() && !envelope.has_temp_rate) {
    return Error{"envelope.temperature_rate",
                 "must be recorded when a residual takes the temperature rate"};
  }
  for (int i = 0; i < kMaxAxes; ++i) {
    const auto& r = residual[static_cast<std::size_t>(i)];
    if (!r) continue;
    const std::string at = "residual[" + std::to_string(i) + "]";
    if (i >= linear.axes)
      return Error{at, "the gyro has only " + std::to_string(linear.axes) + " axes"};
    if (auto s = r->inputs.validate(linear.axes); !s) {
      return Error{at + ".inputs." + s.error().where, s.error().what};
    }
    if (auto s = r->elm.validate(); !s)
      return Error{at + ".elm." + s.error().where, s.error().what};
    if (!(r->elm.layout == r->inputs.flat_layout())) {
      return Error{at + ".elm.input", "must be the flat layout of the residual's inputs (" +
                                          std::to_string(r->inputs.leading_inputs()) +
                                          " inputs before the temperature)"};
    }
    if (r->elm.residual) {
      return Error{at + ".elm.residual", "must be false (the network outputs the correction)"};
    }
  }
  return Done{};
}

}  // namespace gyrogate::model
