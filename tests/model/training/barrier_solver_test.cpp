#include "model/training/barrier_solver.hpp"

#include <gtest/gtest.h>

namespace gyrogate::model::training {
namespace {

ConvexProblem two_dimensional() {
  ConvexProblem p;
  // minimise (x0 - 2)^2 + (x1 - 2)^2 = 0.5 x' (2 I) x - 4 (x0 + x1) + 8
  p.objective_h = 2.0 * Eigen::MatrixXd::Identity(2, 2);
  p.objective_g = Eigen::Vector2d(-4.0, -4.0);
  p.linear_a.resize(0, 2);
  p.linear_b.resize(0);
  p.disk_u.resize(0, 2);
  p.disk_v.resize(0, 2);
  p.disk_u0.resize(0);
  p.disk_v0.resize(0);
  p.disk_radius.resize(0);
  return p;
}

TEST(BarrierSolver, AHalfPlaneBindsAtTheProjection) {
  ConvexProblem p = two_dimensional();
  p.linear_a = Eigen::RowVector2d(1.0, 0.0);  // x0 <= 1
  p.linear_b = Eigen::VectorXd::Constant(1, 1.0);
  auto r = solve_barrier(p, Eigen::Vector2d::Zero());
  ASSERT_TRUE(r.ok()) << r.error().message();
  EXPECT_NEAR(r.value().x(0), 1.0, 1e-6);
  EXPECT_NEAR(r.value().x(1), 2.0, 1e-6);
}

TEST(BarrierSolver, ADiskAndTheEllipsoidBind) {
  ConvexProblem p = two_dimensional();
  // |x0 + j x1| <= 1: the optimum is (1, 1) / sqrt(2).
  p.disk_u = Eigen::RowVector2d(1.0, 0.0);
  p.disk_v = Eigen::RowVector2d(0.0, 1.0);
  p.disk_u0 = Eigen::VectorXd::Zero(1);
  p.disk_v0 = Eigen::VectorXd::Zero(1);
  p.disk_radius = Eigen::VectorXd::Constant(1, 1.0);
  auto r = solve_barrier(p, Eigen::Vector2d::Zero());
  ASSERT_TRUE(r.ok()) << r.error().message();
  EXPECT_NEAR(r.value().x(0), std::sqrt(0.5), 1e-6);
  EXPECT_NEAR(r.value().x(1), std::sqrt(0.5), 1e-6);
  // The ellipsoid x0^2 + 4 x1^2 <= 0.25 as well: both coordinates shrink further.
  p.has_ellipsoid = true;
  p.ellipsoid_q = Eigen::Vector2d(1.0, 4.0).asDiagonal();
  p.ellipsoid_q1 = Eigen::Vector2d::Zero();
  p.ellipsoid_c = -0.25;
  auto e = solve_barrier(p, Eigen::Vector2d::Zero());
  ASSERT_TRUE(e.ok()) << e.error().message();
  const Eigen::VectorXd& x = e.value().x;
  EXPECT_NEAR(x(0) * x(0) + 4.0 * x(1) * x(1), 0.25, 1e-6);
  // Optimality on the ellipse: the gradient of the objective is normal to it.
  const Eigen::Vector2d grad(2.0 * (x(0) - 2.0), 2.0 * (x(1) - 2.0));
  const Eigen::Vector2d normal(2.0 * x(0), 8.0 * x(1));
  EXPECT_NEAR(grad(0) * normal(1) - grad(1) * normal(0), 0.0, 1e-4);
}

TEST(BarrierSolver, AStartOutsideOrBadShapesAreErrors) {
  ConvexProblem p = two_dimensional();
  p.linear_a = Eigen::RowVector2d(1.0, 0.0);
  p.linear_b = Eigen::VectorXd::Constant(1, -1.0);  // x0 <= -1: the start 0 is outside
  auto r = solve_barrier(p, Eigen::Vector2d::Zero());
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().where, "start");
  auto shapes = solve_barrier(p, Eigen::Vector3d::Zero());
  ASSERT_FALSE(shapes.ok());
  EXPECT_EQ(shapes.error().where, "problem");
}

}  // namespace
}  // namespace gyrogate::model::training
