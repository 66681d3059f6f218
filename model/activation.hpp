// Hidden-layer activation functions of the ELM.
//
//   standard sigmoid:          g(z) = 1 / (1 + exp(-z))
//   improved (paper, eq. 3):   g(z) = c / (1 + exp(-a (z - b)))
//     a: steepness, b: horizontal position, c: output-range factor.
//
// Both are evaluated so that no finite input overflows or yields NaN: the exponent is clamped
// to +-kMaxExponent, where exp() is still finite in double precision and the sigmoid has long
// saturated to 0 or 1 (its error there is below 1e-300). Templated on the scalar so Ceres'
// automatic differentiation (ceres::Jet) runs through the same code as inference.
#pragma once

#include <cmath>
#include <span>
#include <string_view>

namespace gyrogate::model {

enum class ActivationKind { kSigmoid, kImproved };

[[nodiscard]] std::string_view to_string(ActivationKind kind);
// Returns false if `name` is neither "sigmoid" nor "improved".
[[nodiscard]] bool parse_activation_kind(std::string_view name, ActivationKind* kind);

// Parameters of the activation. For kSigmoid they are fixed at a = 1, b = 0, c = 1.
struct Activation {
  ActivationKind kind = ActivationKind::kSigmoid;
  double a = 1.0;
  double b = 0.0;
  double c = 1.0;

  static Activation sigmoid() { return {}; }
  static Activation improved(double a, double b, double c) {
    return {ActivationKind::kImproved, a, b, c};
  }
};

inline constexpr double kMaxExponent = 700.0;

// Logistic function 1 / (1 + exp(-z)) for any finite z (NaN in, NaN out).
template <typename T>
T logistic(const T& z) {
  using std::exp;
  const T clamped =
      z > T(kMaxExponent) ? T(kMaxExponent) : (z < T(-kMaxExponent) ? T(-kMaxExponent) : z);
  return T(1.0) / (T(1.0) + exp(-clamped));
}

// The improved activation with explicit parameters.
template <typename T>
T improved_activation(const T& z, const T& a, const T& b, const T& c) {
  return c * logistic(a * (z - b));
}

// g(z) for the given activation.
// The sigmoid is the improved activation at a = 1, b = 0, c = 1, so one formula serves both.
inline double activate(const Activation& act, double z) {
  return improved_activation(z, act.a, act.b, act.c);
}

// z[i] <- g(z[i]) for every i: the ELM's hidden layer, in training and in inference alike. An
// exp() of our own, accurate to about 1 ulp on the clamped range, written so the loop vectorises;
// on x86-64 the AVX-512, AVX2 or SSE2 version is picked at run time for the CPU, elsewhere
// (aarch64: NEON) the target's baseline is vectorised. All of them do the same IEEE operations in
// the same order (no fused multiply-add: the project compiles with -ffp-contract=off, see
// CMakeLists.txt), so a model computes the same bits on every x86-64 and arm64 machine
// (tests/model/cross_arch_test.cpp).
// Agrees with activate() (std::exp) to within a few ulp.
void activate_in_place(const Activation& act, std::span<double> z);

}  // namespace gyrogate::model
