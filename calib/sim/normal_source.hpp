// Portable seeded random numbers for the simulator.
//
// std::mt19937_64's output sequence is fixed by the C++ standard, but the std:: distributions
// are not (their results differ between standard libraries), so the conversions to uniform and
// normal doubles are ours: 53-bit uniforms and the Box-Muller transform. The results then
// depend only on the seed and on std::log/std::sqrt/std::cos/std::sin, which glibc rounds
// correctly or nearly so; a libm that rounds differently can change the last bits.
#pragma once

#include <cstdint>
#include <random>

namespace gyrogate::calib {

// A sub-seed for stream `stream` of a simulation seeded with `seed` (SplitMix64 mixing), so
// that each noise source draws from its own generator: switching one term on or off does not
// change the others' realisations. Distinct (seed, stream) pairs give unrelated sub-seeds.
[[nodiscard]] std::uint64_t derive_seed(std::uint64_t seed, std::uint64_t stream);

// Uniform and standard-normal deviates from one std::mt19937_64. Owns its state; not
// thread-safe (one source per thread). Copying duplicates the state (the copy repeats the
// original's future sequence).
class NormalSource {
 public:
  explicit NormalSource(std::uint64_t seed) : engine_(seed) {}

  // Uniform in [0, 1) with 53 random bits: (g() >> 11) * 2^-53.
  [[nodiscard]] double uniform() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }

  // Standard normal (mean 0, variance 1) by Box-Muller; the pair's second value is kept for
  // the next call.
  [[nodiscard]] double normal();

 private:
  std::mt19937_64 engine_;
  double spare_ = 0.0;
  bool has_spare_ = false;
};

}  // namespace gyrogate::calib
