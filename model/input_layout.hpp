// Which inputs a per-axis model sees for sample n.
//
//   inputs = [raw_dps[n], raw_dps[n-1], ..., raw_dps[n-k+1], (temp_degC[n])]
//
// k = delay_taps. k = 1 without temperature is exactly the paper's one-input model. Before the
// first k-1 samples of a recording exist, the missing taps repeat the first sample, both when a
// dataset is built and when a AxisCompensator starts, so training and inference see the same
// inputs.
#pragma once

#include <string>

#include "base/expected.hpp"

namespace gyrogate::model {

struct InputLayout {
  static constexpr int kMaxDelayTaps = 64;

  int delay_taps = 1;        // k in [1, kMaxDelayTaps]
  bool temperature = false;  // append the sensor temperature [degC]

  [[nodiscard]] int dimension() const { return delay_taps + (temperature ? 1 : 0); }
  [[nodiscard]] static constexpr int max_dimension() { return kMaxDelayTaps + 1; }

  // Fails when delay_taps is outside [1, kMaxDelayTaps].
  [[nodiscard]] Status validate() const {
    if (delay_taps < 1 || delay_taps > kMaxDelayTaps) {
      return Error{"delay_taps", "must be in [1, " + std::to_string(kMaxDelayTaps) + "], got " +
                                     std::to_string(delay_taps)};
    }
    return Done{};
  }

  friend bool operator==(const InputLayout&, const InputLayout&) = default;
};

}  // namespace gyrogate::model
