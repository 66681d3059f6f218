// The turntable's rate per axis for a recording without reference columns: written
// "x=-20,y=0,z=0" (each axis its own rate, deg/s) or "-20" (every axis the same). Pure.
#pragma once

#include <array>
#include <optional>
#include <string_view>

#include "base/expected.hpp"
#include "protocol/recording_csv.hpp"

namespace gyrogate::calib {

struct AxisRates {
  std::array<std::optional<double>, 3> dps;  // x, y, z; empty: not given
};

// Errors name `where` (the option or the argument), the part and the rule: an unknown axis, a
// repeated one, a value that is not a finite number.
[[nodiscard]] Expected<AxisRates> parse_axis_rates(std::string_view text, std::string_view where);

// Fills the reference columns of `r` (which has none) with the constant rates: every axis of the
// recording (x, y, and z when has_z) must have a rate. Errors name `source` and the axis.
[[nodiscard]] Status apply_constant_reference(protocol::Recording& r, const AxisRates& rates,
                                              std::string_view source);

}  // namespace gyrogate::calib
