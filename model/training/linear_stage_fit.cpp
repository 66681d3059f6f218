#include "model/training/linear_stage_fit.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include <ceres/ceres.h>

#include <Eigen/Dense>
#include "model/training/ceres_solve.hpp"

namespace gyrogate::model::training {

namespace {

// Residual of axis `axis` of one sample. Parameter blocks: [0] K (n*n, row-major),
// [1] bias coefficients (n*(degree+1), axis-major), then q (n; only when fitted), then g (n;
// only when fitted), then H (n*3, row-major; only when fitted).
struct LinearStageCost {
  const double* raw;  // n raw rates of this sample
  const double* acc;  // f - f0 of this sample (3; 0 where H's column is not fitted), or nullptr
  double dt;          // T - T_ref
  double reference;
  int axes;
  int degree;
  int axis;
  bool quadratic;
  bool scale_temperature;

  template <typename T>
  bool operator()(T const* const* params, T* residual) const {
    const T* k = params[0];
    const T* bias = params[1];
    T y = quadratic ? params[2][axis] * T(raw[axis] * raw[axis]) : T(0.0);
    for (int j = 0; j < axes; ++j) {
      T b(0.0);
      for (int p = degree; p >= 0; --p) b = b * dt + bias[j * (degree + 1) + p];
      y += k[axis * axes + j] * (T(raw[j]) - b);
    }
    if (scale_temperature) y += params[quadratic ? 3 : 2][axis] * T(dt * raw[axis]);
    if (acc != nullptr) {
      const T* h = params[2 + (quadratic ? 1 : 0) + (scale_temperature ? 1 : 0)];
      for (int j = 0; j < 3; ++j) y += h[axis * 3 + j] * T(acc[j]);
    }
    residual[0] = T(reference) - y;
    return true;
  }
};

// The number of H's columns fitted.
int acc_columns(const LinearFitOptions& o) {
  return static_cast<int>(std::count(o.acceleration.begin(), o.acceleration.end(), true));
}

// f0: the option's, or the component-wise median of the samples' accelerations (0 without).
std::array<double, 3> acc_reference(const LinearSamples& s, const LinearFitOptions& o) {
  if (o.acc_reference_g) return *o.acc_reference_g;
  std::array<double, 3> f0{};
  if (s.acc_g.cols() != 3 || s.acc_g.rows() == 0) return f0;
  for (int j = 0; j < 3; ++j) {
    std::vector<double> v(s.acc_g.col(j).begin(), s.acc_g.col(j).end());
    std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
    f0[static_cast<std::size_t>(j)] = v[v.size() / 2];
  }
  return f0;
}

// f - f0 per sample, with the columns whose H is not fitted 0 (N x 3; 0 rows without any).
Eigen::MatrixXd centred_acc(const LinearSamples& s, const LinearFitOptions& o,
                            const std::array<double, 3>& f0) {
  if (acc_columns(o) == 0) return Eigen::MatrixXd(0, 3);
  Eigen::MatrixXd c(s.acc_g.rows(), 3);
  for (int j = 0; j < 3; ++j) {
    c.col(j) = o.acceleration[static_cast<std::size_t>(j)]
                   ? Eigen::VectorXd(s.acc_g.col(j).array() - f0[static_cast<std::size_t>(j)])
                   : Eigen::VectorXd::Zero(s.acc_g.rows());
  }
  return c;
}

Status check(const LinearSamples& s, const LinearFitOptions& o) {
  const Eigen::Index n = s.raw_dps.cols();
  if (n < 1 || n > LinearStage::kMaxAxes) {
    return Error{"samples.raw_dps", "must have 1 to 3 columns, has " + std::to_string(n)};
  }
  if (s.reference_dps.cols() != n || s.reference_dps.rows() != s.raw_dps.rows() ||
      s.temp_degC.size() != s.raw_dps.rows()) {
    return Error{"samples",
                 "raw_dps, temp_degC and reference_dps must have the same rows "
                 "(and raw and reference the same columns)"};
  }
  if (!s.raw_dps.allFinite()) return Error{"samples.raw_dps", "must be finite"};
  if (!s.temp_degC.allFinite()) return Error{"samples.temp_degC", "must be finite"};
  if (!s.reference_dps.allFinite()) return Error{"samples.reference_dps", "must be finite"};
  if (o.bias_degree < 0 || o.bias_degree > LinearStage::kMaxBiasDegree) {
    return Error{"bias_degree", "must be in [0, 3], got " + std::to_string(o.bias_degree)};
  }
  if (o.reference_temp_degC && !std::isfinite(*o.reference_temp_degC)) {
    return Error{"reference_temp_degC", "must be finite"};
  }
  if (!(o.loss_scale_dps >= 0.0) || !std::isfinite(o.loss_scale_dps)) {
    return Error{"loss_scale_dps", "must be finite and >= 0"};
  }
  if (o.max_iterations < 1) return Error{"max_iterations", "must be >= 1"};
  if (o.scale_temperature && !o.scale) {
    return Error{"scale_temperature", "needs scale (a temperature slope of a fixed K = I)"};
  }
  if (acc_columns(o) > 0) {
    if (s.acc_g.cols() != 3 || s.acc_g.rows() != s.raw_dps.rows()) {
      return Error{"samples.acc_g", "acceleration needs 3 columns (x, y, z) and a row per sample"};
    }
    if (!s.acc_g.allFinite()) return Error{"samples.acc_g", "must be finite"};
  }
  if (o.acc_reference_g) {
    for (const double f : *o.acc_reference_g) {
      if (!std::isfinite(f)) return Error{"acc_reference_g", "must be finite"};
    }
  }
  const Eigen::Index unknowns = (o.scale ? (o.cross_axis ? n : 1) : 0) +
                                (o.scale_temperature ? 1 : 0) + o.bias_degree + 1 +
                                (o.quadratic ? 1 : 0) + acc_columns(o);
  if (s.raw_dps.rows() < unknowns) {
    return Error{"samples", "need at least " + std::to_string(unknowns) + " samples, have " +
                                std::to_string(s.raw_dps.rows())};
  }
  return Done{};
}

// The closed form's design matrix of axis `axis` (see closed_form()) for rows of raw rates,
// T - T_ref and f - f0 (centred_acc(); no rows: f = f0); x must have the rows of raw and the
// design's columns.
void fill_design(const Eigen::MatrixXd& raw, const Eigen::VectorXd& dt, const Eigen::MatrixXd& acc,
                 const LinearFitOptions& o, int axis, Eigen::MatrixXd& x) {
  const int n = static_cast<int>(raw.cols());
  const int k_cols = o.scale ? (o.cross_axis ? n : 1) : 0;
  if (k_cols == n) x.leftCols(n) = raw;
  if (k_cols == 1) x.col(0) = raw.col(axis);
  const int g_cols = o.scale_temperature ? 1 : 0;
  if (g_cols == 1) x.col(k_cols) = dt.array() * raw.col(axis).array();
  for (int p = 0; p <= o.bias_degree; ++p) x.col(k_cols + g_cols + p) = dt.array().pow(p);
  Eigen::Index next = k_cols + g_cols + o.bias_degree + 1;
  for (int j = 0; j < 3; ++j) {
    if (!o.acceleration[static_cast<std::size_t>(j)]) continue;
    if (acc.rows() == 0) {
      x.col(next++).setZero();
    } else {
      x.col(next++) = acc.col(j);
    }
  }
  if (o.quadratic) x.col(x.cols() - 1) = raw.col(axis).array().square();
}

struct ClosedForm {
  LinearStage stage;
  std::array<Eigen::VectorXd, LinearStage::kMaxAxes> residuals;  // per axis, of the fit
};

Expected<ClosedForm> closed_form(const LinearSamples& s, const LinearFitOptions& o) {
  if (auto st = check(s, o); !st) return st.error();
  const int n = static_cast<int>(s.raw_dps.cols());
  const Eigen::Index rows = s.raw_dps.rows();
  const int deg = o.bias_degree;
  const double t_ref = o.reference_temp_degC ? *o.reference_temp_degC : s.temp_degC.mean();

  // 1. Closed form, axis by axis: columns of K's row (raw_0..raw_{n-1}; raw_i alone without
  //    cross_axis; none without scale), (T - T_ref) raw_i with scale_temperature,
  //    (T - T_ref)^0..deg, raw_i^2.
  LinearStage stage;
  stage.axes = n;
  stage.bias_degree = deg;
  stage.reference_temp_degC = t_ref;
  for (auto& row : stage.scale_matrix) row.fill(0.0);
  Eigen::MatrixXd c(n, deg + 1);  // c_ip
  const int k_cols = o.scale ? (o.cross_axis ? n : 1) : 0;
  const int g_cols = o.scale_temperature ? 1 : 0;
  const int a_cols = acc_columns(o);
  const int cols = k_cols + g_cols + deg + 1 + a_cols + (o.quadratic ? 1 : 0);
  Eigen::MatrixXd x(rows, cols);
  const Eigen::VectorXd dt = s.temp_degC.array() - t_ref;
  const std::array<double, 3> f0 = acc_reference(s, o);
  const Eigen::MatrixXd acc = centred_acc(s, o, f0);
  if (a_cols > 0) stage.acc_reference_g = f0;
  std::array<Eigen::VectorXd, LinearStage::kMaxAxes> residuals;
  for (int i = 0; i < n; ++i) {
    fill_design(s.raw_dps, dt, acc, o, i, x);
    // Without scale K_ii = 1 is fixed: the target is what the raw rate leaves.
    const Eigen::VectorXd target = o.scale
                                       ? Eigen::VectorXd(s.reference_dps.col(i))
                                       : Eigen::VectorXd(s.reference_dps.col(i) - s.raw_dps.col(i));
    const Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(x);
    if (qr.rank() < cols) {
      return Error{"samples", "the data do not determine axis " + std::to_string(i) +
                                  "'s parameters (rank " + std::to_string(qr.rank()) + " of " +
                                  std::to_string(cols) +
                                  "): every axis needs rates of its own, and a bias_degree of " +
                                  std::to_string(deg) + " needs " + std::to_string(deg + 1) +
                                  " or more temperatures" +
                                  (g_cols ? ", scale_temperature rates at two or more" : "") +
                                  (a_cols ? ", acceleration a varying acceleration on each "
                                            "accelerometer axis it names"
                                          : "")};
    }
    const Eigen::VectorXd coef = qr.solve(target);
    if (k_cols == n) {
      for (int j = 0; j < n; ++j) stage.scale_matrix[i][j] = coef(j);
    } else {
      stage.scale_matrix[i][i] = k_cols == 1 ? coef(0) : 1.0;
    }
    if (g_cols == 1) stage.scale_temp_per_degC[i] = coef(k_cols);
    for (int p = 0; p <= deg; ++p) c(i, p) = -coef(k_cols + g_cols + p);
    for (int j = 0, m = 0; j < 3; ++j) {
      if (o.acceleration[static_cast<std::size_t>(j)]) {
        stage.acc_sensitivity_dps_per_g[i][static_cast<std::size_t>(j)] =
            coef(k_cols + g_cols + deg + 1 + m++);
      }
    }
    if (o.quadratic) stage.quadratic_per_dps[i] = coef(cols - 1);
    residuals[i] = target - x * coef;
  }
  Eigen::MatrixXd k(n, n);
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) k(i, j) = stage.scale_matrix[i][j];
  }
  const Eigen::FullPivLU<Eigen::MatrixXd> lu(k);
  if (!lu.isInvertible()) return Error{"samples", "the fitted scale matrix is singular"};
  const Eigen::MatrixXd b = lu.solve(c);  // n x (deg+1): b_p = K^-1 c_p
  for (int j = 0; j < n; ++j) {
    for (int p = 0; p <= deg; ++p) stage.bias_dps[j][p] = b(j, p);
  }

  return ClosedForm{stage, residuals};
}

}  // namespace

Expected<LinearStage> fit_linear_stage_closed_form(const LinearSamples& s,
                                                   const LinearFitOptions& o) {
  auto c = closed_form(s, o);
  if (!c) return c.error();
  return c.value().stage;
}

Expected<double> linear_stage_leverage(const LinearSamples& s, const LinearFitOptions& o,
                                       const Eigen::MatrixXd& points_dps,
                                       const Eigen::VectorXd* points_temp_degC) {
  if (auto st = check(s, o); !st) return st.error();
  const int n = static_cast<int>(s.raw_dps.cols());
  if (points_dps.cols() != n) return Error{"points_dps", "needs one column per axis"};
  if (points_temp_degC != nullptr && points_temp_degC->size() != points_dps.rows()) {
    return Error{"points_temp_degC", "needs one temperature per point"};
  }
  const double t_ref = o.reference_temp_degC ? *o.reference_temp_degC : s.temp_degC.mean();
  const int cols = (o.scale ? (o.cross_axis ? n : 1) : 0) + (o.scale_temperature ? 1 : 0) +
                   o.bias_degree + 1 + acc_columns(o) + (o.quadratic ? 1 : 0);
  Eigen::MatrixXd x(s.raw_dps.rows(), cols), p(points_dps.rows(), cols);
  const Eigen::VectorXd dt = s.temp_degC.array() - t_ref;
  const Eigen::MatrixXd acc = centred_acc(s, o, acc_reference(s, o));
  const Eigen::MatrixXd at_rest(0, 3);  // the points at f = f0
  const Eigen::VectorXd at_ref = points_temp_degC != nullptr
                                     ? Eigen::VectorXd(points_temp_degC->array() - t_ref)
                                     : Eigen::VectorXd::Zero(points_dps.rows());
  double worst = 0.0;
  for (int i = 0; i < n; ++i) {
    fill_design(s.raw_dps, dt, acc, o, i, x);
    fill_design(points_dps, at_ref, at_rest, o, i, p);
    // Columns scaled to unit RMS (the leverage does not change) keep X'X well conditioned.
    const Eigen::VectorXd scale =
        (x.colwise().squaredNorm().array() / static_cast<double>(x.rows())).sqrt().max(1e-300);
    const Eigen::MatrixXd xs = x.array().rowwise() / scale.transpose().array();
    const Eigen::MatrixXd ps = p.array().rowwise() / scale.transpose().array();
    const Eigen::LDLT<Eigen::MatrixXd> gram(xs.transpose() * xs);
    if (gram.info() != Eigen::Success || !gram.isPositive()) {
      return std::numeric_limits<double>::infinity();
    }
    const Eigen::MatrixXd h = gram.solve(ps.transpose());  // cols x points
    for (Eigen::Index k = 0; k < ps.rows(); ++k) worst = std::max(worst, ps.row(k).dot(h.col(k)));
  }
  return worst;
}

Expected<LinearFitResult> fit_linear_stage(const LinearSamples& s, const LinearFitOptions& o) {
  auto cf = closed_form(s, o);
  if (!cf) return cf.error();
  const int n = static_cast<int>(s.raw_dps.cols());
  const Eigen::Index rows = s.raw_dps.rows();
  const int deg = o.bias_degree;
  LinearStage stage = cf.value().stage;
  const auto& residuals = cf.value().residuals;
  const Eigen::VectorXd dt = s.temp_degC.array() - stage.reference_temp_degC;

  LinearFitResult result;
  result.closed_form = stage;

  // 2. Ceres from the closed form.
  std::vector<double> kp(static_cast<std::size_t>(n * n)),
      bp(static_cast<std::size_t>(n * (deg + 1))), qp(static_cast<std::size_t>(n)),
      gp(static_cast<std::size_t>(n)), hp(static_cast<std::size_t>(n * 3));
  const bool with_acc = acc_columns(o) > 0;
  const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> acc =
      centred_acc(s, o, stage.acc_reference_g);
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) kp[i * n + j] = stage.scale_matrix[i][j];
    for (int p = 0; p <= deg; ++p) bp[i * (deg + 1) + p] = stage.bias_dps[i][p];
    qp[i] = stage.quadratic_per_dps[i];
    gp[i] = stage.scale_temp_per_degC[i];
    for (int j = 0; j < 3; ++j) hp[i * 3 + j] = stage.acc_sensitivity_dps_per_g[i][j];
  }
  for (int i = 0; i < n; ++i) {
    result.loss_scale_dps[i] = o.loss == RobustLoss::kSquared ? 0.0
                               : o.loss_scale_dps > 0.0
                                   ? o.loss_scale_dps
                                   : default_loss_scale(o.loss, robust_sigma(residuals[i]));
  }
  const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> raw = s.raw_dps;
  ceres::Problem::Options problem_options;
  problem_options.loss_function_ownership = ceres::TAKE_OWNERSHIP;
  ceres::Problem problem(problem_options);
  for (Eigen::Index r = 0; r < rows; ++r) {
    for (int i = 0; i < n; ++i) {
      auto* cost = new ceres::DynamicAutoDiffCostFunction<LinearStageCost, 8>(
          new LinearStageCost{raw.row(r).data(), with_acc ? acc.row(r).data() : nullptr, dt(r),
                              s.reference_dps(r, i), n, deg, i, o.quadratic, o.scale_temperature});
      cost->AddParameterBlock(n * n);
      cost->AddParameterBlock(n * (deg + 1));
      std::vector<double*> blocks = {kp.data(), bp.data()};
      if (o.quadratic) {
        cost->AddParameterBlock(n);
        blocks.push_back(qp.data());
      }
      if (o.scale_temperature) {
        cost->AddParameterBlock(n);
        blocks.push_back(gp.data());
      }
      if (with_acc) {
        cost->AddParameterBlock(n * 3);
        blocks.push_back(hp.data());
      }
      cost->SetNumResiduals(1);
      problem.AddResidualBlock(cost, make_ceres_loss(o.loss, result.loss_scale_dps[i]), blocks);
    }
  }
  if (!o.scale) {
    problem.SetParameterBlockConstant(kp.data());
  } else if (!o.cross_axis && n > 1) {
    std::vector<int> off_diagonal;
    for (int i = 0; i < n; ++i) {
      for (int j = 0; j < n; ++j) {
        if (i != j) off_diagonal.push_back(i * n + j);
      }
    }
    problem.SetManifold(kp.data(), new ceres::SubsetManifold(n * n, off_diagonal));
  }
  if (with_acc && acc_columns(o) < 3) {
    std::vector<int> unused;  // H's columns not fitted stay 0
    for (int i = 0; i < n; ++i) {
      for (int j = 0; j < 3; ++j) {
        if (!o.acceleration[static_cast<std::size_t>(j)]) unused.push_back(i * 3 + j);
      }
    }
    problem.SetManifold(hp.data(), new ceres::SubsetManifold(n * 3, unused));
  }
  SolveTolerances tolerances;
  tolerances.max_iterations = o.max_iterations;
  const auto solved = solve_dense(problem, tolerances);
  if (!solved) return solved.error();
  result.initial_cost = solved.value().initial_cost;
  result.final_cost = solved.value().final_cost;
  result.iterations = solved.value().iterations;
  result.termination = solved.value().termination;
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) stage.scale_matrix[i][j] = kp[i * n + j];
    for (int p = 0; p <= deg; ++p) stage.bias_dps[i][p] = bp[i * (deg + 1) + p];
    stage.quadratic_per_dps[i] = qp[i];
    stage.scale_temp_per_degC[i] = gp[i];
    for (int j = 0; j < 3; ++j) stage.acc_sensitivity_dps_per_g[i][j] = hp[i * 3 + j];
  }
  if (auto st = stage.validate(); !st) {
    return Error{"ceres", "the fit produced an invalid stage (" + st.error().message() + ")"};
  }
  result.stage = stage;
  return result;
}

}  // namespace gyrogate::model::training
