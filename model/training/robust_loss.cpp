#include "model/training/robust_loss.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

#include <ceres/loss_function.h>

namespace gyrogate::model::training {

std::string_view to_string(RobustLoss loss) {
  switch (loss) {
    case RobustLoss::kSquared:
      return "squared";
    case RobustLoss::kHuber:
      return "huber";
    case RobustLoss::kCauchy:
      return "cauchy";
    case RobustLoss::kSoftL1:
      return "soft_l1";
  }
  return "unknown";
}

bool parse_robust_loss(std::string_view name, RobustLoss* loss) {
  for (RobustLoss l :
       {RobustLoss::kSquared, RobustLoss::kHuber, RobustLoss::kCauchy, RobustLoss::kSoftL1}) {
    if (name == to_string(l)) {
      *loss = l;
      return true;
    }
  }
  return false;
}

namespace {

double median(std::vector<double> v) {
  const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  return *mid;
}

}  // namespace

double robust_sigma(const Eigen::VectorXd& r) {
  std::vector<double> v(r.data(), r.data() + r.size());
  const double m = median(v);
  for (double& x : v) x = std::abs(x - m);
  double sigma = 1.4826 * median(std::move(v));
  if (!(sigma > 0.0)) sigma = std::sqrt(r.squaredNorm() / static_cast<double>(r.size()));
  if (!(sigma > 0.0)) sigma = 1e-12;
  return sigma;
}

double default_loss_scale(RobustLoss loss, double sigma) {
  if (loss == RobustLoss::kSquared) return 0.0;
  return (loss == RobustLoss::kCauchy ? 2.385 : 1.345) * sigma;
}

ceres::LossFunction* make_ceres_loss(RobustLoss loss, double scale) {
  switch (loss) {
    case RobustLoss::kSquared:
      return nullptr;
    case RobustLoss::kHuber:
      return new ceres::HuberLoss(scale);
    case RobustLoss::kCauchy:
      return new ceres::CauchyLoss(scale);
    case RobustLoss::kSoftL1:
      return new ceres::SoftLOneLoss(scale);
  }
  return nullptr;
}

}  // namespace gyrogate::model::training
