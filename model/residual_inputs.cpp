#include "model/residual_inputs.hpp"

#include <algorithm>
#include <string>

#include "base/axes.hpp"

namespace gyrogate::model {

int ResidualInputs::max_taps() const {
  return std::max({rate_taps[0], rate_taps[1], rate_taps[2]});
}

void ResidualInputs::gather(std::span<const std::array<double, kMaxAxes>> history,
                            const SensorContext& context, std::span<double> out) const noexcept {
  std::size_t k = 0;
  for (int a = 0; a < kMaxAxes; ++a) {
    for (int t = 0; t < rate_taps[a]; ++t) out[k++] = history[t][a];
  }
  if (temperature_rate) out[k++] = context.temp_rate_degC_per_min;
  for (int a = 0; a < kMaxAxes; ++a) {
    if (acceleration[a]) out[k++] = context.acc_g[a];
  }
  if (temperature) out[k] = context.temp_degC;
}

std::string ResidualInputs::describe(std::span<const std::string> axis_names) const {
  std::string out;
  const auto add = [&out](const std::string& what) { out += (out.empty() ? "" : ", ") + what; };
  for (int a = 0; a < kMaxAxes; ++a) {
    if (rate_taps[a] == 0) continue;
    const auto i = static_cast<std::size_t>(a);
    std::string name = i < axis_names.size() ? axis_names[i] : std::string(axis_name(i));
    if (rate_taps[a] > 1) name += " (" + std::to_string(rate_taps[a]) + " taps)";
    add(name);
  }
  if (temperature_rate) add("dT/dt");
  for (int a = 0; a < kMaxAxes; ++a) {
    if (acceleration[a]) add("acc_" + std::string(axis_name(static_cast<std::size_t>(a))));
  }
  if (temperature) add("T");
  return out;
}

Status ResidualInputs::validate(int axes) const {
  for (int a = 0; a < kMaxAxes; ++a) {
    const std::string where = "rate_taps[" + std::to_string(a) + "]";
    if (rate_taps[a] < 0 || rate_taps[a] > kMaxTaps) {
      return Error{where, "must be in [0, 16], got " + std::to_string(rate_taps[a])};
    }
    if (a >= axes && rate_taps[a] != 0) {
      return Error{where, "must be 0: the gyro has " + std::to_string(axes) + " axes"};
    }
  }
  if (leading_inputs() < 1) {
    return Error{"rate_taps",
                 "at least one input other than the temperature (a raw rate, the temperature "
                 "rate or an acceleration) is needed"};
  }
  return Done{};
}

}  // namespace gyrogate::model
