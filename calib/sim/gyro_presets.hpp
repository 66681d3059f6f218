// Named parameter sets for the gyro error model (calib/sim/gyro_error_model.hpp), each taken from
// a published source named in gyro_presets.cpp:
//   stim300  tactical MEMS, three axes (Sensonor STIM300 datasheet)
//   mpu6000  consumer MEMS, three axes (InvenSense MPU-6000 product specification, published
//            Allan plots)
//   paper    error levels of the order implied by the paper's Table 1 (see SUMMARY.md), two axes
// All presets assume the default 2 kHz sample rate where a value depends on it (quantisation; a
// bandwidth at or above half of another rate is left out, calib/sim/gyro_error_model.hpp).
// gyro_preset_range_of_use_dps() gives the range the calibration scenarios cover.
// stim300 and mpu6000 carry the nonlinear and environmental terms of issue 27 (g- and
// g^2-sensitivity, scale asymmetry, cubic, bias-temperature curve, thermal hysteresis, rate of
// temperature change) and an accelerometer; paper has neither. without_nonlinear_terms()
// (calib/sim/gyro_error_model.hpp) gives the linear gyro these presets were before.
#pragma once

#include <span>
#include <string_view>

#include "base/expected.hpp"
#include "calib/sim/gyro_error_model.hpp"

namespace gyrogate::calib {

// The known preset names, in a fixed order.
[[nodiscard]] std::span<const std::string_view> gyro_preset_names();

// The preset called `name` (exact, lower case). An unknown name gives an Error whose `where` is
// "preset" and whose `what` lists the known names. The returned parameters pass validate().
[[nodiscard]] Expected<GyroErrorParams> gyro_preset(std::string_view name);

// The range of rates (deg/s, +-) the preset's gyro is used over, which the calibration
// scenarios cover (calib/sim/simulation_scenarios.hpp): inside its full scale, with room for a
// held-out rate 1.5 times beyond it. The same error as gyro_preset() for an unknown name.
[[nodiscard]] Expected<double> gyro_preset_range_of_use_dps(std::string_view name);

}  // namespace gyrogate::calib
