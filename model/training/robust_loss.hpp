// The robust losses of the project's Ceres fits (ELM refinement, linear stage fit) and how their
// scale is chosen.
//
// Huber, Cauchy and soft-L1 are Ceres' HuberLoss, CauchyLoss and SoftLOneLoss. Their default
// scale is tuning * sigma, sigma = 1.4826 * MAD of a first (least-squares) solution's residuals,
// tuning 1.345 for Huber and soft-L1, 2.385 for Cauchy: 95 % efficiency under Gaussian noise.
#pragma once

#include <string_view>

#include <Eigen/Core>

namespace ceres {
class LossFunction;
}

namespace gyrogate::model::training {

enum class RobustLoss { kSquared, kHuber, kCauchy, kSoftL1 };

[[nodiscard]] std::string_view to_string(RobustLoss loss);
[[nodiscard]] bool parse_robust_loss(std::string_view name, RobustLoss* loss);

// 1.4826 * MAD of r (a consistent estimate of the standard deviation under Gaussian noise),
// falling back to the RMS when the MAD is 0, and to 1e-12 when that is 0 too (an exact fit: any
// scale leaves it where it is). r must not be empty.
[[nodiscard]] double robust_sigma(const Eigen::VectorXd& r);

// tuning * sigma for `loss` (0 for the squared loss).
[[nodiscard]] double default_loss_scale(RobustLoss loss, double sigma);

// A new Ceres loss of `loss` at `scale` (nullptr for the squared loss); the caller (a Problem
// with TAKE_OWNERSHIP) owns it.
[[nodiscard]] ceres::LossFunction* make_ceres_loss(RobustLoss loss, double scale);

}  // namespace gyrogate::model::training
