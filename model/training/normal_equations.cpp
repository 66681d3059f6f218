#include "model/training/normal_equations.hpp"

#include <algorithm>

#include "model/target_clones.hpp"

namespace gyrogate::model::training {

namespace {

constexpr std::size_t kLanes = 8;
constexpr std::size_t kRowBlock = 512;  // 21 columns of 512 doubles: 86 KiB, within L2

// sum_k a[k] * b[k] (b == nullptr: sum_k a[k]) with kLanes partial sums.
inline double dot(const double* __restrict a, const double* __restrict b, std::size_t n) {
  double acc[kLanes] = {};
  std::size_t k = 0;
  if (b != nullptr) {
    for (; k + kLanes <= n; k += kLanes) {
      for (std::size_t u = 0; u < kLanes; ++u) acc[u] += a[k + u] * b[k + u];
    }
    for (std::size_t u = 0; k < n; ++k, ++u) acc[u] += a[k] * b[k];
  } else {
    for (; k + kLanes <= n; k += kLanes) {
      for (std::size_t u = 0; u < kLanes; ++u) acc[u] += a[k + u];
    }
    for (std::size_t u = 0; k < n; ++k, ++u) acc[u] += a[k];
  }
  return ((acc[0] + acc[4]) + (acc[2] + acc[6])) + ((acc[1] + acc[5]) + (acc[3] + acc[7]));
}

}  // namespace

GYROGATE_TARGET_CLONES void accumulate_normal_equations(const double* hidden, std::size_t n,
                                                        std::size_t l, const double* targets,
                                                        bool output_bias, double* gram,
                                                        double* rhs) {
  const std::size_t cols = l + (output_bias ? 1 : 0);
  std::fill(gram, gram + cols * cols, 0.0);
  std::fill(rhs, rhs + cols, 0.0);
  for (std::size_t r0 = 0; r0 < n; r0 += kRowBlock) {
    const std::size_t len = std::min(kRowBlock, n - r0);
    for (std::size_t j = 0; j < l; ++j) {
      const double* cj = hidden + j * n + r0;
      for (std::size_t i = j; i < l; ++i) gram[j * cols + i] += dot(hidden + i * n + r0, cj, len);
      rhs[j] += dot(targets + r0, cj, len);
      if (output_bias) gram[j * cols + l] += dot(cj, nullptr, len);
    }
    if (output_bias) rhs[l] += dot(targets + r0, nullptr, len);
  }
  for (std::size_t j = 0; j < cols; ++j) {  // mirror the lower triangle
    for (std::size_t i = j + 1; i < cols; ++i) gram[i * cols + j] = gram[j * cols + i];
  }
  if (output_bias) gram[l * cols + l] = static_cast<double>(n);
}

}  // namespace gyrogate::model::training
