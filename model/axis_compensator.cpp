#include "model/axis_compensator.hpp"

namespace gyrogate::model {

double AxisCompensator::correct(double raw_dps, double temp_degC) noexcept {
  if (!model_) return raw_dps;
  return model_->predict_one(line_.push(raw_dps, model_->layout.delay_taps), temp_degC);
}

}  // namespace gyrogate::model
