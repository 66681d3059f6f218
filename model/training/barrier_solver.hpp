// A small convex solver for the lead filter's design (model/training/lead_filter_fit): minimise
//
//   0.5 x' H x + g' x                                   (H symmetric positive semi-definite)
//
// over x in R^n subject to
//
//   A x <= b                                            (linear rows)
//   (U_i x + u_i)^2 + (V_i x + v_i)^2 <= r_i^2          (disks: |complex affine| <= r)
//   x' Q x + q' x + c <= 0                              (one ellipsoid, Q symmetric PSD; optional)
//
// by the logarithmic barrier method (Boyd & Vandenberghe, Convex Optimization, 11.3): Newton's
// method on t f0(x) - sum log(-phi_i(x)) for t growing by `t_factor` until the duality gap bound
// m / t is below `gap` (in the objective's units), each Newton step backtracked to stay strictly
// inside. The start must be strictly inside every constraint, and the farther inside the better
// conditioned the first steps (the lead filter's design starts from a point it knows to be well
// inside). Dense, n up to a few dozen, constraints up to a few thousand. Pure; allocates its
// work matrices per call.
#pragma once

#include <Eigen/Dense>

#include "base/expected.hpp"

namespace gyrogate::model::training {

struct ConvexProblem {
  Eigen::MatrixXd objective_h;                    // n x n
  Eigen::VectorXd objective_g;                    // n
  Eigen::MatrixXd linear_a;                       // m1 x n (may have 0 rows)
  Eigen::VectorXd linear_b;                       // m1
  Eigen::MatrixXd disk_u, disk_v;                 // m2 x n
  Eigen::VectorXd disk_u0, disk_v0, disk_radius;  // m2
  bool has_ellipsoid = false;
  Eigen::MatrixXd ellipsoid_q;   // n x n
  Eigen::VectorXd ellipsoid_q1;  // n
  double ellipsoid_c = 0.0;
};

struct BarrierOptions {
  double gap = 1e-9;     // stop when (number of constraints) / t is below this, > 0
  double t_start = 1.0;  // > 0
  double t_factor = 20.0;
  int max_newton_steps = 60;  // per centring
};

struct BarrierResult {
  Eigen::VectorXd x;
  int newton_steps = 0;  // in all
};

// Errors: shapes that disagree ("problem"), a start not strictly inside ("start": which kind of
// constraint), or a Newton system that cannot be solved ("newton").
[[nodiscard]] Expected<BarrierResult> solve_barrier(const ConvexProblem& problem,
                                                    const Eigen::VectorXd& start,
                                                    const BarrierOptions& options = {});

}  // namespace gyrogate::model::training
