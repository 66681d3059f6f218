#include "model/linear_stage.hpp"

#include <cmath>
#include <string>

namespace gyrogate::model {

LinearStage LinearStage::identity(int axes) {
  LinearStage s;
  s.axes = axes;
  for (int i = 0; i < kMaxAxes; ++i) s.scale_matrix[i][i] = i < axes ? 1.0 : 0.0;
  return s;
}

double LinearStage::bias_at(int axis, double temp_degC) const noexcept {
  const double dt = temp_degC - reference_temp_degC;
  const auto& c = bias_dps[static_cast<std::size_t>(axis)];
  double b = 0.0;
  for (int p = bias_degree; p >= 0; --p) b = b * dt + c[static_cast<std::size_t>(p)];  // Horner
  return b;
}

std::array<double, LinearStage::kMaxAxes> LinearStage::evaluate(
    std::span<const double, kMaxAxes> raw_dps, double temp_degC) const noexcept {
  std::array<double, kMaxAxes> centred{};
  for (int j = 0; j < axes; ++j) centred[j] = raw_dps[j] - bias_at(j, temp_degC);
  std::array<double, kMaxAxes> out{};
  const double dt = temp_degC - reference_temp_degC;
  for (int i = 0; i < axes; ++i) {
    double y = quadratic_per_dps[i] * raw_dps[i] * raw_dps[i];
    for (int j = 0; j < axes; ++j) y += scale_matrix[i][j] * centred[j];
    // Skipped at g = 0, so a stage without K(T) gives what it gave before, bit for bit (and
    // a temperature it does not use may be anything).
    if (scale_temp_per_degC[i] != 0.0) y += scale_temp_per_degC[i] * dt * raw_dps[i];
    out[i] = y;
  }
  return out;
}

bool LinearStage::uses_acceleration() const noexcept {
  for (const auto& row : acc_sensitivity_dps_per_g) {
    for (const double h : row) {
      if (h != 0.0) return true;
    }
  }
  return false;
}

void LinearStage::add_acceleration(std::span<const double, 3> acc_g,
                                   std::span<double, kMaxAxes> rate_dps) const noexcept {
  for (int i = 0; i < axes; ++i) {
    double y = 0.0;
    for (int j = 0; j < 3; ++j)
      y += acc_sensitivity_dps_per_g[i][j] * (acc_g[j] - acc_reference_g[j]);
    rate_dps[i] += y;
  }
}

namespace {

std::string index2(const char* name, int i, int j) {
  return std::string(name) + "[" + std::to_string(i) + "][" + std::to_string(j) + "]";
}

Status check_entry(double v, bool used, const std::string& where) {
  if (!std::isfinite(v)) return Error{where, "must be finite"};
  if (!used && v != 0.0) return Error{where, "must be 0 (beyond the stage's axes or degree)"};
  return Done{};
}

}  // namespace

Status LinearStage::validate() const {
  if (axes < 1 || axes > kMaxAxes) {
    return Error{"axes", "must be in [1, 3], got " + std::to_string(axes)};
  }
  if (bias_degree < 0 || bias_degree > kMaxBiasDegree) {
    return Error{"bias_degree", "must be in [0, 3], got " + std::to_string(bias_degree)};
  }
  if (!std::isfinite(reference_temp_degC)) return Error{"reference_temp_degC", "must be finite"};
  for (int j = 0; j < kMaxAxes; ++j) {
    for (int p = 0; p <= kMaxBiasDegree; ++p) {
      if (auto s =
              check_entry(bias_dps[j][p], j < axes && p <= bias_degree, index2("bias_dps", j, p));
          !s) {
        return s;
      }
    }
  }
  for (int i = 0; i < kMaxAxes; ++i) {
    for (int j = 0; j < kMaxAxes; ++j) {
      if (auto s =
              check_entry(scale_matrix[i][j], i < axes && j < axes, index2("scale_matrix", i, j));
          !s) {
        return s;
      }
    }
    if (auto s = check_entry(quadratic_per_dps[i], i < axes,
                             "quadratic_per_dps[" + std::to_string(i) + "]");
        !s) {
      return s;
    }
    if (auto s = check_entry(scale_temp_per_degC[i], i < axes,
                             "scale_temp_per_degC[" + std::to_string(i) + "]");
        !s) {
      return s;
    }
    for (int j = 0; j < 3; ++j) {
      if (auto s = check_entry(acc_sensitivity_dps_per_g[i][j], i < axes,
                               index2("acc_sensitivity_dps_per_g", i, j));
          !s) {
        return s;
      }
    }
    if (auto s =
            check_entry(acc_reference_g[i], true, "acc_reference_g[" + std::to_string(i) + "]");
        !s) {
      return s;
    }
  }
  return Done{};
}

}  // namespace gyrogate::model
