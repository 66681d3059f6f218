// The ELM's output for one sample in one vectorised pass: the compensator's hot path.
#pragma once

#include <cstddef>
#include <span>

#include "model/activation.hpp"

namespace gyrogate::model {

// sum_i beta[i] g(b[i] + sum_j W[i][j] x[j]) in normalised units, for l neurons and d inputs.
// weights: column-major l x d (W[i][j] at weights[j * l + i]); x: the normalised inputs.
// No allocation. Vectorised (AVX-512, AVX2 or SSE2, picked at run time) with the same
// operations, and the same fixed summation order, in every version.
[[nodiscard]] double elm_output(const double* weights, const double* biases,
                                const double* output_weights, std::size_t l, const double* x,
                                std::size_t d, const Activation& activation);

// The arguments of one elm_output() call.
struct ElmNetwork {
  const double* weights = nullptr;
  const double* biases = nullptr;
  const double* output_weights = nullptr;
  std::size_t l = 0;
  std::size_t d = 0;
  Activation activation;
};

// out[n] = elm_output() of *networks[n] for the inputs x[n], for every n, in one call (the axes
// of one sample): the same code runs each network, so every result equals elm_output()'s bit for
// bit. `x` and `out` hold networks.size() entries. No allocation.
void elm_outputs(std::span<const ElmNetwork* const> networks, const double* const* x, double* out);

}  // namespace gyrogate::model
