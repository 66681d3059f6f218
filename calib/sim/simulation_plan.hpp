// A simulation plan file (`gyrocal simulate --plan plan.toml`): the segments of one simulated
// run on a rate table in a thermal chamber, in TOML (docs/formats.md):
//
//   [[segment]]
//   duration_s = 10.0                 # required, > 0
//   x = { kind = "sine", amplitude_dps = 50.0, frequency_hz = 1.0 }   # optional, default 0
//   y = -20.0                         # a number: a constant rate
//   z = 0.0
//   temperature_degC = 25.0           # or: temperature = { kind = "ramp", from_degC = 5.0,
//                                     #   to_degC = 45.0, degC_per_min = 2.0 }; default: the
//                                     #   gyro's reference temperature
//   tilt = { axis = "x", angle_deg = 90.0 }   # optional: the attitude at the segment's start
//                                     #   (default: go on from the previous segment; level, z up)
//   offset_m = [2.0, 0.0, 0.0]        # optional: the sensor's offset from the centre [m]
//   vibration = { amplitude_g = 2.0, frequency_hz = 50.0, direction = "z" }   # optional
//
// Profiles, temperatures, tilt, offset and vibration in the syntax of calib/sim/profile_toml.hpp
// (calib/sim/specific_force.hpp for what they do), each in the segment's own time. Unknown keys are
// refused. Errors: "plan.toml:LINE:COLUMN" for TOML syntax; "plan.toml: LINE:COLUMN:
// segment[2].x.frequency_hz" (segments from 1, the place of the value or of the table that lacks a
// key) for a missing or bad key. Pure (the caller reads the file).
#pragma once

#include <string_view>

#include "base/expected.hpp"
#include "calib/sim/simulator.hpp"

namespace gyrogate::calib {

// default_temp_degC: the temperature of a segment that gives none.
[[nodiscard]] Expected<SimulationPlan> parse_simulation_plan(std::string_view text,
                                                             std::string_view source,
                                                             double default_temp_degC);

}  // namespace gyrogate::calib
