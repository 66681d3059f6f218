// Portable, seeded random numbers for the model library.
//
// std::mt19937_64's output sequence is fixed by the C++ standard, but
// std::uniform_real_distribution is not: its results differ between standard libraries. Model files
// must be byte-identical for the same seed everywhere, so the conversion to doubles is ours.
#pragma once

#include <cstdint>
#include <random>

namespace gyrogate::model::training {

class Random {
 public:
  explicit Random(std::uint64_t seed) : engine_(seed) {}

  // Uniform in [0, 1) with 53 random bits.
  double uniform() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }
  // Uniform in [lo, hi).
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }

 private:
  std::mt19937_64 engine_;
};

}  // namespace gyrogate::model::training
