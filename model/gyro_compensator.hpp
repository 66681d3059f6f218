// Applies a GyroModel (model/gyro_model.hpp) to a stream of raw samples of one gyro, one at a
// time. The model is immutable and shared; the compensator's state is the delay line
// (model/delay_line.hpp) of the last history_rows() raw samples of every axis (for the lead
// filter and the residuals' taps) and the
// temperature-rate estimator (model/temperature_rate.hpp, the model's filter). On a fresh or reset
// compensator the delay line is filled with the first sample it sees (as model/input_layout.hpp
// does for a recording's start). A compensator without a model passes the raw rates through
// (in_envelope = false).
//
// The residual networks run packed (model/residual_kernel.hpp): the output equals
// GyroModel::evaluate()'s to rounding (about 1e-15 of the residual terms), not bit for bit.
// Constructing a compensator with a model allocates (the packed networks, shared by copies);
// correct() is allocation-free and never throws. A compensator belongs to one thread at a time.
#pragma once

#include <algorithm>
#include <array>
#include <memory>
#include <span>

#include "model/delay_line.hpp"
#include "model/gyro_model.hpp"
#include "model/residual_kernel.hpp"

namespace gyrogate::model {

class GyroCompensator {
 public:
  GyroCompensator() = default;
  explicit GyroCompensator(std::shared_ptr<const GyroModel> model);

  // raw_dps[0..axes) [deg/s] (later entries ignored), the sensor temperature [degC].
  [[nodiscard]] GyroOutput correct(std::span<const double, GyroModel::kMaxAxes> raw_dps,
                                   double temp_degC) noexcept {
    return correct(raw_dps, SensorContext{temp_degC});
  }
  // The same with the accelerations when context.has_acc; context.temp_rate_degC_per_min is
  // ignored: the compensator estimates it from the temperatures it is given.
  [[nodiscard]] GyroOutput correct(std::span<const double, GyroModel::kMaxAxes> raw_dps,
                                   const SensorContext& context) noexcept;

  void reset() noexcept {
    line_.reset();
    temp_rate_.reset();
  }

  [[nodiscard]] const std::shared_ptr<const GyroModel>& model() const { return model_; }

 private:
  std::shared_ptr<const GyroModel> model_;
  std::shared_ptr<const ResidualKernel> kernel_;  // null without a model
  static constexpr int kMaxRows = std::max(LeadFilter::kMaxTaps, ResidualInputs::kMaxTaps);
  using Row = std::array<double, GyroModel::kMaxAxes>;

  // The envelope with the temperature rate and the accelerations, and the residuals: the part of
  // correct() for a model whose envelope has them (apart, so that the common path stays short).
  [[gnu::noinline]] bool add_with_context(std::span<const Row> history, const SensorContext& given,
                                          Row& rate_dps) noexcept;

  int rows_ = 1;                   // model_->history_rows()
  DelayLine<Row, kMaxRows> line_;  // one row of raw rates [deg/s] per sample
  TemperatureRateEstimator temp_rate_;
  bool needs_acc_ = false;        // model_->needs_acceleration()
  bool linear_acc_ = false;       // model_->linear.uses_acceleration()
  bool needs_temp_rate_ = false;  // model_->needs_temperature_rate()
};

}  // namespace gyrogate::model
