#include "model/gyro_compensator.hpp"

namespace gyrogate::model {

GyroCompensator::GyroCompensator(std::shared_ptr<const GyroModel> model)
    : model_(std::move(model)),
      kernel_(model_ ? std::make_shared<const ResidualKernel>(*model_) : nullptr),
      rows_(model_ ? model_->history_rows() : 1),
      temp_rate_(model_ && model_->needs_temperature_rate()
                     ? TemperatureRateEstimator(model_->temperature_rate)
                     : TemperatureRateEstimator()),
      needs_acc_(model_ && model_->needs_acceleration()),
      linear_acc_(model_ && model_->linear.uses_acceleration()),
      needs_temp_rate_(model_ && model_->needs_temperature_rate()) {}

GyroOutput GyroCompensator::correct(std::span<const double, GyroModel::kMaxAxes> raw_dps,
                                    const SensorContext& given) noexcept {
  const double temp_degC = given.temp_degC;
  const std::array<double, GyroModel::kMaxAxes> now{raw_dps[0], raw_dps[1], raw_dps[2]};
  if (!model_) return {now, false};
  const std::span<const Row> history = line_.push(now, rows_);
  // GyroModel::evaluate() with the residuals packed (see the header).
  const std::span<const double, GyroModel::kMaxAxes> current(history[0]);
  const LeadFilter& lead = model_->lead;
  GyroOutput out{lead.is_identity() ? model_->linear.evaluate(current, temp_degC)
                                    : model_->linear.evaluate(lead.apply(history), temp_degC),
                 false};
  if (linear_acc_ && given.has_acc) model_->linear.add_acceleration(given.acc_g, out.rate_dps);
  const TrainedEnvelope& envelope = model_->envelope;
  if (!envelope.has_temp_rate && !envelope.has_acceleration) {
    out.in_envelope = envelope.contains(current, temp_degC);  // the rates and the temperature
    if (out.in_envelope) kernel_->add_to(history, given, out.rate_dps);
  } else {
    out.in_envelope = add_with_context(history, given, out.rate_dps);
  }
  return out;
}

bool GyroCompensator::add_with_context(std::span<const Row> history, const SensorContext& given,
                                       Row& rate_dps) noexcept {
  SensorContext context = given;
  context.temp_rate_degC_per_min = needs_temp_rate_ ? temp_rate_.update(given.temp_degC) : 0.0;
  const bool inside = model_->envelope.contains(
                          std::span<const double, GyroModel::kMaxAxes>(history[0]), context) &&
                      (context.has_acc || !needs_acc_);
  if (inside) kernel_->add_to(history, context, rate_dps);
  return inside;
}

}  // namespace gyrogate::model
