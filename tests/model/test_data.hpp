// Deterministic data sets shared by the model tests.
#pragma once

#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

#include "model/training/dataset.hpp"

namespace gyrogate::model::testing {

// Box-Muller on the standard-fixed mt19937_64 sequence, so tests see the same numbers everywhere.
class Gaussian {
 public:
  explicit Gaussian(std::uint64_t seed) : engine_(seed) {}
  double operator()() {
    const double u1 = (static_cast<double>(engine_() >> 11) + 0.5) * 0x1.0p-53;
    const double u2 = static_cast<double>(engine_() >> 11) * 0x1.0p-53;
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * M_PI * u2);
  }
  double uniform(double lo, double hi) {
    return lo + (hi - lo) * static_cast<double>(engine_() >> 11) * 0x1.0p-53;
  }

 private:
  std::mt19937_64 engine_;
};

// y = f(x) on n points uniform in [lo, hi], plus Gaussian noise of std `noise`.
template <typename F>
training::Dataset one_input(F f, int n, double lo, double hi, double noise, std::uint64_t seed) {
  Gaussian g(seed);
  training::Dataset d;
  d.inputs.resize(n, 1);
  d.targets.resize(n);
  for (int i = 0; i < n; ++i) {
    const double x = g.uniform(lo, hi);
    d.inputs(i, 0) = x;
    d.targets(i) = f(x) + noise * g();
  }
  return d;
}

}  // namespace gyrogate::model::testing
