// The linear stage's inverse (model/linear_stage.hpp): for a reference rate r and temperature T,
// the raw rates u with K (u - b(T)) + q u^2 + g (T - T_ref) u = r (per axis products), i.e. what a
// sensor without lag would have output.
// The lead filter's identification and design take it as their target
// (model/training/lead_filter_fit), for the training and for the held-out causal floor.
// By the fixed point u <- K^-1 (r - q u^2 - g (T - T_ref) u) + b from q = g = 0: each step shrinks
// the error by about 2 |q u| + |g (T - T_ref)| (0.04 at q = 2e-4 per deg/s and 100 deg/s, 0.002 at
// g = 1e-4 / degC and 20 degC), so eight steps are exact to far below any gyro's noise; a stage
// whose quadratic folds over (2 |q u| >= 1) stops at the eighth.
#pragma once

#include <array>
#include <span>

#include <Eigen/Dense>

#include "model/linear_stage.hpp"

namespace gyrogate::model::training {

class StageInverse {
 public:
  // The stage's K must be invertible (a fitted stage's is).
  explicit StageInverse(const LinearStage& stage);

  // reference[0..axes) [deg/s]; entries from axes on are 0.
  [[nodiscard]] std::array<double, LinearStage::kMaxAxes> operator()(
      std::span<const double, LinearStage::kMaxAxes> reference_dps, double temp_degC) const;

 private:
  LinearStage stage_;
  Eigen::MatrixXd k_inverse_;
};

}  // namespace gyrogate::model::training
