#include "model/activation.hpp"

#include "model/exp_kernel.hpp"
#include "model/target_clones.hpp"

namespace gyrogate::model {

std::string_view to_string(ActivationKind kind) {
  return kind == ActivationKind::kSigmoid ? "sigmoid" : "improved";
}

bool parse_activation_kind(std::string_view name, ActivationKind* kind) {
  if (name == "sigmoid") {
    *kind = ActivationKind::kSigmoid;
    return true;
  }
  if (name == "improved") {
    *kind = ActivationKind::kImproved;
    return true;
  }
  return false;
}

GYROGATE_TARGET_CLONES void activate_in_place(const Activation& act, std::span<double> z) {
  const double a = act.a, b = act.b, c = act.c;
  double* v = z.data();
  const std::size_t n = z.size();
  for (std::size_t i = 0; i < n; ++i) {
    double e = -a * (v[i] - b);
    e = e < kMaxExponent ? e : kMaxExponent;  // value selects, so the loop vectorises
    e = e > -kMaxExponent ? e : -kMaxExponent;
    v[i] = c / (1.0 + detail::exp_clamped(e));
  }
}

}  // namespace gyrogate::model
