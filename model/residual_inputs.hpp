// Which inputs a residual ELM of a gyro model (model/gyro_model.hpp) sees for sample n:
//
//   inputs = [raw_0[n] .. raw_0[n-k0+1], raw_1[n] .. raw_1[n-k1+1], raw_2[n] ..,
//             (dT/dt[n]), (acc_0[n]), (acc_1[n]), (acc_2[n]), (temp_degC[n])]
//
// k_a = rate_taps[a] (0: axis a is not an input), so a residual of axis x may see y's and z's
// raw rates (cross-axis coupling) and their delay taps (dynamics); dT/dt is the temperature's
// rate of change [degC/min] (model/temperature_rate.hpp), acc_a the specific force along the
// sensor's axis a [g] (model/sensor_context.hpp): the acceleration-dependent errors (g-sensitivity,
// vibration rectification) and the thermal-gradient ones (a bias that follows dT/dt, hysteresis
// between warming and cooling). At least one input other than the temperature.
// The ELM's own InputLayout (model/input_layout.hpp, one axis) cannot say this; the residual's
// ElmModel carries the flat layout {delay_taps = every input but the temperature, temperature},
// whose dimension is the same (the temperature last), so ElmModel::predict_one applies as is.
#pragma once

#include <array>
#include <span>
#include <string>

#include "base/axes.hpp"
#include "base/expected.hpp"
#include "model/input_layout.hpp"
#include "model/sensor_context.hpp"

namespace gyrogate::model {

struct ResidualInputs {
  static constexpr int kMaxAxes = static_cast<int>(gyrogate::kMaxAxes);  // base/axes.hpp, as an int
  static constexpr int kMaxTaps = 16;                                    // per axis
  static constexpr int kMaxDimension = kMaxAxes * kMaxTaps + 1 + kMaxAxes + 1;

  std::array<int, kMaxAxes> rate_taps{1, 0, 0};
  bool temperature = false;
  bool temperature_rate = false;
  std::array<bool, kMaxAxes> acceleration{};  // acc_a an input

  [[nodiscard]] int rate_inputs() const { return rate_taps[0] + rate_taps[1] + rate_taps[2]; }
  [[nodiscard]] int acceleration_inputs() const {
    return (acceleration[0] ? 1 : 0) + (acceleration[1] ? 1 : 0) + (acceleration[2] ? 1 : 0);
  }
  [[nodiscard]] bool needs_acceleration() const { return acceleration_inputs() > 0; }
  // The inputs before the temperature.
  [[nodiscard]] int leading_inputs() const {
    return rate_inputs() + (temperature_rate ? 1 : 0) + acceleration_inputs();
  }
  [[nodiscard]] int dimension() const { return leading_inputs() + (temperature ? 1 : 0); }
  [[nodiscard]] int max_taps() const;
  // The ElmModel layout of the same dimension (see above).
  [[nodiscard]] InputLayout flat_layout() const { return {leading_inputs(), temperature}; }

  // Writes the dimension() inputs into out. history[t][a]: axis a's raw rate t samples ago
  // (t = 0 now), at least max_taps() rows. Allocation-free.
  void gather(std::span<const std::array<double, kMaxAxes>> history, const SensorContext& context,
              std::span<double> out) const noexcept;

  // Taps in [0, 16], none on axes >= `axes`, at least one input other than the temperature
  // (the accelerometer has three axes whatever the gyro's). Errors name the field.
  [[nodiscard]] Status validate(int axes) const;

  // The inputs in their order, for people: "x, y (3 taps), dT/dt, acc_z, T" (axis a's raw rate
  // by axis_names[a], its taps when more than one).
  [[nodiscard]] std::string describe(std::span<const std::string> axis_names) const;

  friend bool operator==(const ResidualInputs&, const ResidualInputs&) = default;
};

}  // namespace gyrogate::model
