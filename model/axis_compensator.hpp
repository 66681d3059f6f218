// Per-axis compensation on the real-time path.
//
// A AxisCompensator applies one axis' model to a stream of raw samples, one at a time. The model it
// holds is immutable and shared (several compensators, and a reloading thread, may hold the same
// one); the compensator's only state is the axis' delay line of the last k raw samples
// (model/delay_line.hpp). On a fresh or reset compensator the delay line is filled with the first
// sample it sees, as make_dataset does for the start of a recording.
//
// correct() is allocation-free and never throws. A compensator belongs to one thread at a time.
#pragma once

#include <memory>

#include "model/delay_line.hpp"
#include "model/elm.hpp"
#include "model/input_layout.hpp"

namespace gyrogate::model {

class AxisCompensator {
 public:
  // Bypass: correct() returns the raw rate unchanged.
  AxisCompensator() = default;
  // nullptr also means bypass.
  explicit AxisCompensator(std::shared_ptr<const ElmModel> model) : model_(std::move(model)) {}

  // The corrected rate [deg/s] for a raw rate [deg/s] and the sensor temperature [degC] (used
  // only by models whose layout includes temperature).
  [[nodiscard]] double correct(double raw_dps, double temp_degC = 0.0) noexcept;

  // Forgets the delay line (after a gap in the stream, for instance).
  void reset() noexcept { line_.reset(); }

  [[nodiscard]] bool is_bypass() const { return model_ == nullptr; }
  [[nodiscard]] const std::shared_ptr<const ElmModel>& model() const { return model_; }

 private:
  std::shared_ptr<const ElmModel> model_;
  DelayLine<double, InputLayout::kMaxDelayTaps> line_;  // the raw rates [deg/s]
};

}  // namespace gyrogate::model
