#include "model/training/barrier_solver.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

namespace gyrogate::model::training {

namespace {

// The constraint values phi_i(x) (all < 0 inside), in the order linear, disks, ellipsoid; disks
// with their real and imaginary parts.
struct Values {
  Eigen::VectorXd linear, disk_re, disk_im, disk;
  double ellipsoid = -1.0;
};

Values values(const ConvexProblem& p, const Eigen::VectorXd& x) {
  Values v;
  v.linear = p.linear_a * x - p.linear_b;
  v.disk_re = p.disk_u * x + p.disk_u0;
  v.disk_im = p.disk_v * x + p.disk_v0;
  v.disk =
      (v.disk_re.array().square() + v.disk_im.array().square() - p.disk_radius.array().square())
          .matrix();
  if (p.has_ellipsoid)
    v.ellipsoid = x.dot(p.ellipsoid_q * x) + p.ellipsoid_q1.dot(x) + p.ellipsoid_c;
  return v;
}

bool inside(const Values& v) {
  return (v.linear.size() == 0 || v.linear.maxCoeff() < 0.0) &&
         (v.disk.size() == 0 || v.disk.maxCoeff() < 0.0) && v.ellipsoid < 0.0;
}

// t f0(x) - sum log(-phi_i(x)); +inf outside.
double barrier(const ConvexProblem& p, const Eigen::VectorXd& x, double t) {
  const Values v = values(p, x);
  if (!inside(v)) return std::numeric_limits<double>::infinity();
  double f = t * (0.5 * x.dot(p.objective_h * x) + p.objective_g.dot(x));
  f -= (-v.linear.array()).log().sum();
  f -= (-v.disk.array()).log().sum();
  if (p.has_ellipsoid) f -= std::log(-v.ellipsoid);
  return f;
}

// The matrices of one Newton step, kept from step to step: the same sizes every step, so the
// solve allocates them once (the stacked rows are (m1 + 3 m2) x n, megabytes for a lead filter's
// frequency grid).
struct NewtonWorkspace {
  Eigen::MatrixXd rows, dgrad, hess, full;
  Eigen::LDLT<Eigen::MatrixXd> ldlt;
};

// The Newton step of the barrier at x for parameter t; `decrement` the Newton decrement squared.
Expected<Eigen::VectorXd> newton_step(const ConvexProblem& p, const Eigen::VectorXd& x, double t,
                                      double& decrement, NewtonWorkspace& w) {
  const Eigen::Index n = x.size(), m1 = p.linear_a.rows(), m2 = p.disk_u.rows();
  const Values v = values(p, x);
  Eigen::VectorXd grad = t * (p.objective_h * x + p.objective_g);
  Eigen::MatrixXd& hess = w.hess;
  hess = t * p.objective_h;
  // Each constraint's gradient g_i enters the gradient as g_i / s_i and the Hessian as
  // g_i g_i' / s_i^2 (s_i = -phi_i), its own curvature H_i as H_i / s_i: stacked as rows whose
  // Gram matrix is that sum.
  Eigen::MatrixXd& rows = w.rows;
  rows.resize(m1 + 3 * m2, n);
  const Eigen::ArrayXd s1 = -v.linear.array();
  grad += p.linear_a.transpose() * s1.inverse().matrix();
  rows.topRows(m1) = s1.inverse().matrix().asDiagonal() * p.linear_a;
  const Eigen::ArrayXd s2 = -v.disk.array();
  Eigen::MatrixXd& dgrad = w.dgrad;
  dgrad = (2.0 * v.disk_re.array()).matrix().asDiagonal() * p.disk_u +
          (2.0 * v.disk_im.array()).matrix().asDiagonal() * p.disk_v;
  grad += dgrad.transpose() * s2.inverse().matrix();
  const Eigen::VectorXd root = (2.0 / s2).sqrt().matrix();
  rows.middleRows(m1, m2) = s2.inverse().matrix().asDiagonal() * dgrad;
  rows.middleRows(m1 + m2, m2) = root.asDiagonal() * p.disk_u;
  rows.bottomRows(m2) = root.asDiagonal() * p.disk_v;
  hess.selfadjointView<Eigen::Lower>().rankUpdate(rows.transpose());
  if (p.has_ellipsoid) {
    const double s = -v.ellipsoid;
    const Eigen::VectorXd eg = 2.0 * p.ellipsoid_q * x + p.ellipsoid_q1;
    grad += eg / s;
    hess.selfadjointView<Eigen::Lower>().rankUpdate(eg, 1.0 / (s * s));
    hess += (2.0 / s) * p.ellipsoid_q;
  }
  // A ridge of 1e-14 of the largest curvature: a direction nothing bends must not make the
  // system singular; the step stays a descent direction.
  Eigen::MatrixXd& full = w.full;
  full = hess.selfadjointView<Eigen::Lower>();
  full.diagonal().array() += 1e-14 * std::max(full.diagonal().maxCoeff(), 1.0);
  w.ldlt.compute(full);
  if (w.ldlt.info() != Eigen::Success) return Error{"newton", "the Newton system is singular"};
  Eigen::VectorXd dx = -w.ldlt.solve(grad);
  decrement = -grad.dot(dx);
  if (!std::isfinite(decrement)) return Error{"newton", "the Newton step is not finite"};
  return dx;
}

}  // namespace

Expected<BarrierResult> solve_barrier(const ConvexProblem& p, const Eigen::VectorXd& start,
                                      const BarrierOptions& o) {
  const Eigen::Index n = start.size();
  if (p.objective_h.rows() != n || p.objective_h.cols() != n || p.objective_g.size() != n ||
      p.linear_a.cols() != n || p.linear_a.rows() != p.linear_b.size() || p.disk_u.cols() != n ||
      p.disk_v.cols() != n || p.disk_u.rows() != p.disk_v.rows() ||
      p.disk_u.rows() != p.disk_u0.size() || p.disk_u.rows() != p.disk_v0.size() ||
      p.disk_u.rows() != p.disk_radius.size() ||
      (p.has_ellipsoid &&
       (p.ellipsoid_q.rows() != n || p.ellipsoid_q.cols() != n || p.ellipsoid_q1.size() != n))) {
    return Error{"problem", "the shapes of the objective and the constraints disagree"};
  }
  if (!(o.gap > 0.0) || !(o.t_start > 0.0) || !(o.t_factor > 1.0) || o.max_newton_steps < 1) {
    return Error{"options", "gap and t_start must be > 0, t_factor > 1, max_newton_steps >= 1"};
  }
  {
    const Values v = values(p, start);
    if (v.linear.size() > 0 && !(v.linear.maxCoeff() < 0.0)) {
      return Error{"start", "is not strictly inside a linear constraint"};
    }
    if (v.disk.size() > 0 && !(v.disk.maxCoeff() < 0.0)) {
      return Error{"start", "is not strictly inside a disk constraint"};
    }
    if (!(v.ellipsoid < 0.0)) return Error{"start", "is not strictly inside the ellipsoid"};
  }
  const double m =
      static_cast<double>(p.linear_a.rows() + p.disk_u.rows() + (p.has_ellipsoid ? 1 : 0));
  BarrierResult result;
  Eigen::VectorXd x = start;
  NewtonWorkspace workspace;
  for (double t = o.t_start;; t *= o.t_factor) {
    for (int k = 0; k < o.max_newton_steps; ++k) {
      double decrement = 0.0;
      auto dx = newton_step(p, x, t, decrement, workspace);
      if (!dx) return dx.error();
      ++result.newton_steps;
      if (decrement <= 2e-10) break;
      const double f = barrier(p, x, t);
      double a = 1.0;
      for (int h = 0; h < 60; ++h, a *= 0.5) {
        if (barrier(p, x + a * dx.value(), t) <= f - 0.25 * a * decrement) break;
      }
      x += a * dx.value();
    }
    if (m / t < o.gap) break;
  }
  result.x = std::move(x);
  return result;
}

}  // namespace gyrogate::model::training
