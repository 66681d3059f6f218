#include "model/elm_kernel.hpp"

#include "model/elm.hpp"
#include "model/exp_kernel.hpp"
#include "model/target_clones.hpp"

namespace gyrogate::model {

namespace {

// elm_output()'s arithmetic, inlined into each vectorised version of elm_output() and
// elm_outputs(), so that both run the same operations in the same order.
[[gnu::always_inline]] inline double network_output(const double* __restrict weights,
                                                    const double* __restrict biases,
                                                    const double* __restrict output_weights,
                                                    std::size_t l, const double* __restrict x,
                                                    std::size_t d, const Activation& activation) {
  constexpr std::size_t kLanes = 8;
  alignas(64) double z[ElmModel::kMaxHiddenNeurons];
  const double x0 = x[0];
  for (std::size_t i = 0; i < l; ++i) z[i] = biases[i] + weights[i] * x0;
  for (std::size_t j = 1; j < d; ++j) {
    const double xj = x[j];
    const double* column = weights + j * l;
    for (std::size_t i = 0; i < l; ++i) z[i] += column[i] * xj;
  }
  const double a = activation.a, b = activation.b, c = activation.c;
  double acc[kLanes] = {};
  std::size_t i = 0;
  for (; i + kLanes <= l; i += kLanes) {
    for (std::size_t u = 0; u < kLanes; ++u) {
      double e = -a * (z[i + u] - b);
      e = e < kMaxExponent ? e : kMaxExponent;
      e = e > -kMaxExponent ? e : -kMaxExponent;
      acc[u] += output_weights[i + u] * (c / (1.0 + detail::exp_clamped(e)));
    }
  }
  for (std::size_t u = 0; i < l; ++i, ++u) {
    double e = -a * (z[i] - b);
    e = e < kMaxExponent ? e : kMaxExponent;
    e = e > -kMaxExponent ? e : -kMaxExponent;
    acc[u] += output_weights[i] * (c / (1.0 + detail::exp_clamped(e)));
  }
  return ((acc[0] + acc[4]) + (acc[2] + acc[6])) + ((acc[1] + acc[5]) + (acc[3] + acc[7]));
}

}  // namespace

GYROGATE_TARGET_CLONES double elm_output(const double* __restrict weights,
                                         const double* __restrict biases,
                                         const double* __restrict output_weights, std::size_t l,
                                         const double* __restrict x, std::size_t d,
                                         const Activation& activation) {
  return network_output(weights, biases, output_weights, l, x, d, activation);
}

GYROGATE_TARGET_CLONES void elm_outputs(std::span<const ElmNetwork* const> networks,
                                        const double* const* x, double* out) {
  for (std::size_t n = 0; n < networks.size(); ++n) {
    const ElmNetwork& w = *networks[n];
    out[n] = network_output(w.weights, w.biases, w.output_weights, w.l, x[n], w.d, w.activation);
  }
}

}  // namespace gyrogate::model
