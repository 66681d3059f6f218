// The gyro's axes: how many a frame, a model or a recording may have, and their names. The one
// place the names "x", "y", "z" are spelt; every folder uses these. Pure; any thread.
#pragma once

#include <array>
#include <cstddef>
#include <string_view>

namespace gyrogate {

// A gyro has one to three axes; axis 0 is x, 1 is y, 2 is z.
inline constexpr std::size_t kMaxAxes = 3;

inline constexpr std::array<std::string_view, kMaxAxes> kAxisNames = {"x", "y", "z"};

// "x", "y", "z" for axis 0, 1, 2; "?" for any other index (it names no axis).
[[nodiscard]] constexpr std::string_view axis_name(std::size_t axis) {
  return axis < kMaxAxes ? kAxisNames[axis] : std::string_view("?");
}

}  // namespace gyrogate
