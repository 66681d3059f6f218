// The linear calibration stage of one gyro with 1 to 3 axes (n = axes):
//
//   corrected_i = sum_j K_ij (raw_j - b_j(T)) + q_i raw_i^2 + g_i (T - T_ref) raw_i,
//   b_j(T)      = sum_p bias_j[p] (T - T_ref)^p,         i, j in [0, n), p in [0, bias_degree]
//
// raw [deg/s], T the sensor temperature [degC], T_ref = reference_temp_degC.
//  - b(T): the raw output at rest, per axis, a polynomial of degree 0 to 3 in the temperature
//    around T_ref (centring keeps the coefficients well scaled for a fit).
//  - K: the full n x n inverse scale-and-misalignment matrix (diagonal: 1 / scale factor,
//    off-diagonal: cross-axis coupling), applied to the bias-free raw rates. It is the inverse
//    map, so a fit estimates it directly from (raw, reference) pairs without inverting anything.
//  - q: a per-axis quadratic term on the axis' own raw rate (scale-factor non-linearity).
//  - g: the temperature slope of K_ii [1/degC], the scale factor's temperature coefficient
//    (K(T)): K_ii(T) = K_ii + g_i (T - T_ref) on the raw rate. A sensor whose scale grows by
//    d_i per degC (calib/sim/gyro_error_model.hpp: (1 + s_i + d_i (T - T_ref)) w_i) is undone by
//    g_i = -d_i / (1 + s_i)^2 to first order; what is left, of order (d_i (T - T_ref))^2 w_i, is
//    6e-4 deg/s at 100 ppm/degC, 20 degC and 160 deg/s. It multiplies the raw rate, not the
//    bias-free one, so that the output stays linear in the unknowns (g_i (T - T_ref) b_i is a
//    temperature polynomial, which c(T) takes up). 0 on a stage fitted at one temperature
//    (model files without the key, docs/formats.md).
//  - H: the acceleration sensitivity [deg/s per g], added to the output as
//      corrected_i += sum_j H_ij (f_j - f0_j),
//    f the specific force the accelerometer beside the gyro reads [g] and f0 the one at the
//    calibration's rest attitude (acc_reference_g): the bias that g-sensitivity adds when the
//    gyro is tilted, spun at an offset or shaken (calib/sim/gyro_error_model.hpp, G). It is linear
//    in f, so it belongs here with the other linear terms; what is not linear in f (rectification
//    f^2) is the residual networks' work. A sample without accelerations gets no such term: the
//    stage is then the one at f = f0, the attitude its bias was fitted at. 0 on a stage fitted
//    without accelerations (model files without the key, docs/formats.md).
// Why this form: with c(T) = K b(T) the output is linear in (K, c, q, g), so a closed-form
// linear least-squares solution exists (the robust fit starts from it,
// model/training/linear_stage_fit) and every parameter is identifiable from rates about each axis
// at a few temperatures.
//
// Entries of the fixed 3 x 3 / 3 x 4 arrays beyond `axes` or `bias_degree` are not used by
// evaluate(); validate() requires them to be zero, so that two equal stages compare equal.
// evaluate() is pure, allocation-free and never throws.
#pragma once

#include <array>
#include <span>

#include "base/axes.hpp"
#include "base/expected.hpp"

namespace gyrogate::model {

struct LinearStage {
  static constexpr int kMaxAxes = static_cast<int>(gyrogate::kMaxAxes);  // base/axes.hpp, as an int
  static constexpr int kMaxBiasDegree = 3;

  int axes = 1;         // n in [1, 3]
  int bias_degree = 0;  // in [0, 3]
  double reference_temp_degC = 25.0;
  // bias_dps[j][p]: coefficient of (T - T_ref)^p of axis j's bias [deg/s / degC^p].
  std::array<std::array<double, kMaxBiasDegree + 1>, kMaxAxes> bias_dps{};
  // scale_matrix[i][j] = K_ij [1].
  std::array<std::array<double, kMaxAxes>, kMaxAxes> scale_matrix{
      {{1.0, 0.0, 0.0}, {0.0, 1.0, 0.0}, {0.0, 0.0, 1.0}}};
  // quadratic_per_dps[i] = q_i [1 / (deg/s)].
  std::array<double, kMaxAxes> quadratic_per_dps{};
  // scale_temp_per_degC[i] = g_i [1/degC].
  std::array<double, kMaxAxes> scale_temp_per_degC{};
  // acc_sensitivity_dps_per_g[i][j] = H_ij [deg/s / g]; acc_reference_g[j] = f0_j [g].
  std::array<std::array<double, 3>, kMaxAxes> acc_sensitivity_dps_per_g{};
  std::array<double, 3> acc_reference_g{};

  // The identity stage of n axes (corrected = raw).
  [[nodiscard]] static LinearStage identity(int axes);

  // b_j(T) [deg/s].
  [[nodiscard]] double bias_at(int axis, double temp_degC) const noexcept;

  // corrected[0..n) for raw[0..n) [deg/s] at temp_degC; entries from n on are set to 0.
  [[nodiscard]] std::array<double, kMaxAxes> evaluate(std::span<const double, kMaxAxes> raw_dps,
                                                      double temp_degC) const noexcept;

  // Whether any H_ij is non-zero (then a sample's accelerations change the output).
  [[nodiscard]] bool uses_acceleration() const noexcept;

  // rate_dps[i] += sum_j H_ij (acc_g[j] - f0_j) for i < axes: the term evaluate() leaves out,
  // for a sample with accelerations (SensorContext::acc_g, x y z [g]).
  void add_acceleration(std::span<const double, 3> acc_g,
                        std::span<double, kMaxAxes> rate_dps) const noexcept;

  // axes and bias_degree in range, every value finite, unused entries zero. Errors name the
  // field, e.g. "scale_matrix[1][2]".
  [[nodiscard]] Status validate() const;

  friend bool operator==(const LinearStage&, const LinearStage&) = default;
};

}  // namespace gyrogate::model
