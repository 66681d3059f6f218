#include "model/lead_filter.hpp"

#include <cmath>
#include <string>

namespace gyrogate::model {

LeadFilter LeadFilter::identity(int axes) {
  LeadFilter f;
  f.axes = axes;
  return f;
}

std::array<double, LeadFilter::kMaxAxes> LeadFilter::apply(
    std::span<const std::array<double, kMaxAxes>> history) const noexcept {
  std::array<double, kMaxAxes> out{};
  for (int a = 0; a < axes; ++a) {
    const auto& c = coefficients[static_cast<std::size_t>(a)];
    double sum = 0.0;
    for (int k = 0; k < taps; ++k) {
      sum += c[static_cast<std::size_t>(k)] *
             history[static_cast<std::size_t>(k)][static_cast<std::size_t>(a)];
    }
    out[static_cast<std::size_t>(a)] = sum;
  }
  return out;
}

Status LeadFilter::validate() const {
  if (axes < 1 || axes > kMaxAxes) {
    return Error{"axes", "must be in [1, 3], got " + std::to_string(axes)};
  }
  if (taps < 1 || taps > kMaxTaps) {
    return Error{"taps", "must be in [1, 32], got " + std::to_string(taps)};
  }
  for (int a = 0; a < kMaxAxes; ++a) {
    const SensorDynamics& d = sensor[static_cast<std::size_t>(a)];
    const std::string sensor_at = "sensor[" + std::to_string(a) + "]";
    if (auto st = d.validate(); !st)
      return Error{sensor_at + "." + st.error().where, st.error().what};
    if (a >= axes && !d.none())
      return Error{sensor_at, "must be none (the filter has " + std::to_string(axes) + " axes)"};
  }
  for (int a = 0; a < kMaxAxes; ++a) {
    const std::string at = "coefficients[" + std::to_string(a) + "]";
    const auto& c = coefficients[static_cast<std::size_t>(a)];
    double sum = 0.0;
    for (int k = 0; k < kMaxTaps; ++k) {
      const double v = c[static_cast<std::size_t>(k)];
      const std::string entry = at + "[" + std::to_string(k) + "]";
      if (!std::isfinite(v)) return Error{entry, "must be finite"};
      if (a < axes && k < taps) {
        sum += v;
      } else if (a >= axes && v != (k == 0 ? 1.0 : 0.0)) {
        return Error{entry,
                     "must be the identity's (the filter has " + std::to_string(axes) + " axes)"};
      } else if (a < axes && v != 0.0) {
        return Error{entry, "must be 0 (beyond the filter's " + std::to_string(taps) + " taps)"};
      }
    }
    if (a < axes && std::abs(sum - 1.0) > 1e-9) {
      return Error{at,
                   "must sum to 1 (unit gain at DC: a constant rate passes unchanged), sums to " +
                       std::to_string(sum)};
    }
  }
  return Done{};
}

}  // namespace gyrogate::model
