// 2 pi, the radians of one turn: the one definition the simulator's and the filters' files share
// (a file-local copy in each would clash in their library's unity batch). Pure.
#pragma once

#include <numbers>

namespace gyrogate {

inline constexpr double kTwoPi = 2.0 * std::numbers::pi;

}  // namespace gyrogate
