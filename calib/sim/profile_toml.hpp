// Rate and temperature profiles written as TOML values: the one syntax of simulation plans
// (calib/sim/simulation_plan.hpp) and of `gyrocal simulate --profile-x ...` (docs/formats.md).
//
// A rate profile (calib/sim/turntable_profile.hpp), deg/s, s, Hz, rad:
//   -20.0                                                      constant
//   { kind = "constant", rate_dps = -20.0 }
//   { kind = "steps", steps = [ { duration_s = 1.0, rate_dps = 10.0 }, ... ] }
//   { kind = "sine", amplitude_dps = 5.0, frequency_hz = 1.0, offset_dps = 0.0, phase_rad = 0.0 }
//   { kind = "chirp", amplitude_dps = 2.0, start_frequency_hz = 0.5, end_frequency_hz = 30.0,
//     duration_s = 10.0, offset_dps = 0.0 }
//   { kind = "ramp", start_dps = -100.0, end_dps = 100.0, duration_s = 10.0 }
//   { kind = "sum", parts = [ <profile>, <profile>, ... ] }
//   { kind = "sequence", segments = [ { duration_s = 2.0, profile = <profile> }, ... ] }
// offset_dps and phase_rad are optional (0); every other key is required, unknown keys are
// refused.
// A temperature (calib/sim/gyro_error_model.hpp TemperatureProfile), degC, s, degC/min:
//   25.0                                                       constant
//   { kind = "constant", degC = 25.0 }
//   { kind = "self_heating", start_degC = 25.0, rise_degC = 5.0, time_constant_s = 600.0 }
//   { kind = "ramp", from_degC = 5.0, to_degC = 45.0, degC_per_min = 2.0 }
// What moves the sensor besides the rates (calib/sim/specific_force.hpp), keys of a plan's segment:
//   tilt = { axis = "x", angle_deg = 90.0 }       axis: x, y, z, -x, -y, -z or [ax, ay, az]
//   offset_m = [2.0, 0.0, 0.0]                     the sensor's offset from the centre [m]
//   vibration = { amplitude_g = 2.0, frequency_hz = 50.0, direction = "z", phase_rad = 0.0 }
//                                                  direction as tilt's axis, default "z";
//                                                  phase_rad optional (0)
//
// Errors: `where` is "SOURCE:LINE:COLUMN: KEY.PATH" (the place of the offending value and the
// key path from `key_path`, e.g. "plan.toml:7:5: segment[2].x.parts[1].frequency_hz"), `what`
// the rule. Pure.
#pragma once

#include <string>
#include <string_view>

#include <toml++/toml.h>

#include "base/expected.hpp"
#include "calib/sim/gyro_error_model.hpp"
#include "calib/sim/specific_force.hpp"
#include "calib/sim/turntable_profile.hpp"

namespace gyrogate::calib {

[[nodiscard]] Expected<RateProfile> rate_profile_from_toml(const toml::node& node,
                                                           std::string_view source,
                                                           const std::string& key_path);
[[nodiscard]] Expected<TemperatureProfile> temperature_from_toml(const toml::node& node,
                                                                 std::string_view source,
                                                                 const std::string& key_path);

[[nodiscard]] Expected<Vector3> vector3_from_toml(const toml::node& node, std::string_view source,
                                                  const std::string& key_path);
[[nodiscard]] Expected<TableTilt> tilt_from_toml(const toml::node& node, std::string_view source,
                                                 const std::string& key_path);
[[nodiscard]] Expected<LinearVibration> vibration_from_toml(const toml::node& node,
                                                            std::string_view source,
                                                            const std::string& key_path);

// The same from the text of one TOML value (a command-line option's argument), parsed as the
// document `KEY = TEXT`; `option` (e.g. "--profile-x") is both the SOURCE and the KEY of errors.
[[nodiscard]] Expected<RateProfile> parse_rate_profile_text(std::string_view text,
                                                            std::string_view option);
[[nodiscard]] Expected<TemperatureProfile> parse_temperature_text(std::string_view text,
                                                                  std::string_view option);

}  // namespace gyrogate::calib
