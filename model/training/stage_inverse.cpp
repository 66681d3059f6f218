#include "model/training/stage_inverse.hpp"

namespace gyrogate::model::training {

StageInverse::StageInverse(const LinearStage& stage) : stage_(stage) {
  const int n = stage.axes;
  Eigen::MatrixXd k(n, n);
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) k(i, j) = stage.scale_matrix[i][j];
  }
  k_inverse_ = k.inverse();
}

std::array<double, LinearStage::kMaxAxes> StageInverse::operator()(
    std::span<const double, LinearStage::kMaxAxes> reference_dps, double temp_degC) const {
  const int n = stage_.axes;
  Eigen::VectorXd ref(n), u(n), b(n);
  for (int a = 0; a < n; ++a) {
    ref(a) = reference_dps[static_cast<std::size_t>(a)];
    b(a) = stage_.bias_at(a, temp_degC);
  }
  u = k_inverse_ * ref + b;
  const double dt = temp_degC - stage_.reference_temp_degC;
  for (int step = 0; step < 8; ++step) {
    Eigen::VectorXd bent = ref;
    for (int a = 0; a < n; ++a) {
      bent(a) -=
          stage_.quadratic_per_dps[a] * u(a) * u(a) + stage_.scale_temp_per_degC[a] * dt * u(a);
    }
    u = k_inverse_ * bent + b;
  }
  std::array<double, LinearStage::kMaxAxes> out{};
  for (int a = 0; a < n; ++a) out[static_cast<std::size_t>(a)] = u(a);
  return out;
}

}  // namespace gyrogate::model::training
