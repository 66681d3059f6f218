// Fitting the linear calibration stage (model/linear_stage.hpp) of one gyro from samples of
// (raw rates, temperature, reference rates).
//
// 1. Closed form: with c(T) = K b(T) the stage is linear in its parameters (with cross_axis
//    false only K's diagonal is a parameter, with scale false none of K),
//      reference_i = sum_j K_ij raw_j + g_i (T - T_ref) raw_i - sum_p c_ip (T - T_ref)^p
//                    + q_i raw_i^2 + sum_j H_ij (f_j - f0_j),
//    solved per axis by a column-pivoting QR of the design matrix; then b_p = K^-1 c_p.
//    Fails, naming the option or the data, when the design is rank-deficient (an axis never
//    turned, a temperature polynomial over one temperature, ...).
// 2. Ceres, from the closed form, on the stage's own parameters (K, the bias coefficients, q,
//    g, H)
//    with automatic differentiation, one residual per sample and axis under the chosen robust
//    loss (model/training/robust_loss.hpp); the scale of each axis' loss comes from the MAD of
//    that axis' closed-form residuals unless given. With the squared loss it lands on the closed
//    form.
#pragma once

#include <array>
#include <optional>
#include <string>

#include <Eigen/Core>

#include "base/expected.hpp"
#include "model/linear_stage.hpp"
#include "model/training/robust_loss.hpp"

namespace gyrogate::model::training {

// N samples of a gyro with n axes: raw_dps and reference_dps N x n [deg/s], temp_degC N [degC],
// acc_g N x 3 [g] the accelerometer's x, y, z (0 columns: none; needed for
// LinearFitOptions::acceleration).
struct LinearSamples {
  Eigen::MatrixXd raw_dps;
  Eigen::VectorXd temp_degC;
  Eigen::MatrixXd reference_dps;
  Eigen::MatrixXd acc_g;
};

struct LinearFitOptions {
  int bias_degree = 0;                        // in [0, 3]
  std::optional<double> reference_temp_degC;  // nullopt: the mean training temperature
  bool quadratic = true;                      // false: q stays 0
  // true: the scale's temperature slope g (K(T), model/linear_stage.hpp) is fitted; it needs
  // rates about each axis at two or more temperatures, and scale.
  bool scale_temperature = false;
  // Less structure, for data that cannot determine the whole stage (the paper's turntable runs
  // turn every axis at the same rate; a single constant rate shows no scale):
  bool cross_axis = true;  // false: K diagonal (no misalignment or coupling)
  bool scale = true;       // false: K = I (bias, temperature and quadratic terms only)
  // acceleration[j]: H's column j (every axis' sensitivity to the accelerometer's axis j,
  // model/linear_stage.hpp) is fitted; the others stay 0. Needs samples.acc_g, and an axis j
  // whose acceleration varies (else the design is rank-deficient).
  std::array<bool, 3> acceleration{};
  // f0 (LinearStage::acc_reference_g); nullopt: the component-wise median of samples.acc_g (a
  // calibration run spends most of its rows level: the attitude at rest).
  std::optional<std::array<double, 3>> acc_reference_g;
  RobustLoss loss = RobustLoss::kHuber;
  double loss_scale_dps = 0.0;  // > 0: one fixed scale for every axis; 0: from the MAD
  int max_iterations = 100;
};

struct LinearFitResult {
  LinearStage stage;                                           // the robust fit
  LinearStage closed_form;                                     // step 1
  std::array<double, LinearStage::kMaxAxes> loss_scale_dps{};  // per axis; 0 for squared
  double initial_cost = 0.0;  // Ceres' 0.5 * sum rho(r^2) [(deg/s)^2]
  double final_cost = 0.0;
  int iterations = 0;
  std::string termination;
};

[[nodiscard]] Expected<LinearFitResult> fit_linear_stage(const LinearSamples& samples,
                                                         const LinearFitOptions& options);

// How well the closed form under `options` determines the stage at the raw rates of
// points_dps (one row per point, one column per axis, at T_ref): the largest over axes and
// points of x_p' (X'X)^-1 x_p, X the design matrix and x_p the point's row of it. It is the
// variance of the fitted output there in units of the noise variance: about (parameters / N)
// where the data are, large at rates the data reach in no direction (axes that always moved
// together, a rate range never turned). Infinity for a singular design. points_temp_degC: the
// points' temperatures (one per row; nullptr: T_ref), for the temperature terms' extrapolation.
[[nodiscard]] Expected<double> linear_stage_leverage(
    const LinearSamples& samples, const LinearFitOptions& options,
    const Eigen::MatrixXd& points_dps, const Eigen::VectorXd* points_temp_degC = nullptr);

// Step 1 alone (least squares, no Ceres): cheap enough to compare structures by validation.
[[nodiscard]] Expected<LinearStage> fit_linear_stage_closed_form(const LinearSamples& samples,
                                                                 const LinearFitOptions& options);

}  // namespace gyrogate::model::training
