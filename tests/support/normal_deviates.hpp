// Standard normal deviates by Box-Muller from a fixed-seed engine: the same sequence for a seed on
// every machine (std::normal_distribution's algorithm is the library's choice), for the tests'
// synthetic gyro noise. Header-only, for tests.
#pragma once

#include <cmath>
#include <cstdint>
#include <numbers>
#include <random>

namespace gyrogate::testing {

class NormalDeviates {
 public:
  explicit NormalDeviates(std::uint64_t seed) : engine_(seed) {}
  double operator()() {
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    const double u1 = (static_cast<double>(engine_() >> 11) + 0.5) * 0x1.0p-53;  // (0, 1)
    const double u2 = static_cast<double>(engine_() >> 11) * 0x1.0p-53;          // [0, 1)
    const double r = std::sqrt(-2.0 * std::log(u1));
    spare_ = r * std::sin(2.0 * std::numbers::pi * u2);
    has_spare_ = true;
    return r * std::cos(2.0 * std::numbers::pi * u2);
  }

 private:
  std::mt19937_64 engine_;
  double spare_ = 0.0;
  bool has_spare_ = false;
};

}  // namespace gyrogate::testing
