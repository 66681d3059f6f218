#include "model/training/pso.hpp"

#include <cmath>
#include <numeric>

#include <gtest/gtest.h>

namespace gyrogate::model::training {
namespace {

double sphere(std::span<const double> x) {
  return std::inner_product(x.begin(), x.end(), x.begin(), 0.0);
}

double rastrigin(std::span<const double> x) {
  double f = 10.0 * static_cast<double>(x.size());
  for (double v : x) f += v * v - 10.0 * std::cos(2.0 * M_PI * v);
  return f;
}

PsoBounds box(int d, double lo, double hi) {
  return {std::vector<double>(d, lo), std::vector<double>(d, hi), {}};
}

TEST(Pso, FindsTheSphereMinimum) {
  PsoOptions o;
  o.swarm_size = 20;
  o.iterations = 200;
  auto r = minimize_pso(sphere, box(5, -5.12, 5.12), o);
  ASSERT_TRUE(r.ok()) << r.error().message();
  EXPECT_LT(r.value().best_fitness, 1e-8);
  for (double x : r.value().best_position) EXPECT_NEAR(x, 0.0, 1e-4);
  EXPECT_EQ(r.value().evaluations, 20 * 201);
}

TEST(Pso, FindsTheRastriginGlobalMinimum) {
  PsoOptions o;
  o.swarm_size = 40;
  o.iterations = 300;
  o.seed = 3;
  auto r = minimize_pso(rastrigin, box(2, -5.12, 5.12), o);
  ASSERT_TRUE(r.ok());
  EXPECT_LT(r.value().best_fitness, 1e-6);  // local minima are at f >= 0.99
  for (double x : r.value().best_position) EXPECT_NEAR(x, 0.0, 1e-4);
}

TEST(Pso, ConvergenceIsMonotoneAndEndsAtTheBest) {
  PsoOptions o;
  o.iterations = 50;
  auto r = minimize_pso(rastrigin, box(3, -5.12, 5.12), o).value();
  ASSERT_EQ(r.convergence.size(), 51u);
  for (std::size_t i = 1; i < r.convergence.size(); ++i) {
    EXPECT_LE(r.convergence[i], r.convergence[i - 1]);
  }
  EXPECT_EQ(r.convergence.back(), r.best_fitness);
  EXPECT_LT(r.convergence.back(), r.convergence.front());
}

TEST(Pso, IntegerDimensionsAreEvaluatedRounded) {
  // Minimum of (n - 3.4)^2 over integers n in [1, 20] is at n = 3.
  const PsoObjective f = [](std::span<const double> x) {
    EXPECT_EQ(x[0], std::round(x[0]));
    return (x[0] - 3.4) * (x[0] - 3.4) + x[1] * x[1];
  };
  PsoBounds b{{1.0, -1.0}, {20.0, 1.0}, {true, false}};
  auto r = minimize_pso(f, b, PsoOptions{}).value();
  EXPECT_EQ(r.best_position[0], 3.0);
  EXPECT_NEAR(r.best_position[1], 0.0, 1e-3);
}

TEST(Pso, StaysInsideTheBox) {
  const PsoObjective f = [](std::span<const double> x) {
    EXPECT_GE(x[0], 2.0);
    EXPECT_LE(x[0], 3.0);
    return x[0];  // minimum on the lower bound
  };
  auto r = minimize_pso(f, PsoBounds{{2.0}, {3.0}, {}}, PsoOptions{}).value();
  EXPECT_EQ(r.best_position[0], 2.0);
}

TEST(Pso, SameSeedSameResultAndNonFiniteValuesLose) {
  const PsoObjective f = [](std::span<const double> x) {
    return x[0] > 0.5 ? std::nan("") : sphere(x);
  };
  PsoOptions o;
  o.iterations = 30;
  auto a = minimize_pso(f, box(2, -1, 1), o).value();
  auto b = minimize_pso(f, box(2, -1, 1), o).value();
  EXPECT_EQ(a.best_position, b.best_position);
  EXPECT_EQ(a.convergence, b.convergence);
  EXPECT_LE(a.best_position[0], 0.5);
}

TEST(Pso, BatchEvaluatorIsUsedForEverySwarm) {
  int batches = 0;
  const PsoBatchEvaluator eval = [&](const PsoObjective& f, std::span<const std::vector<double>> xs,
                                     std::span<double> out) {
    ++batches;
    for (std::size_t i = xs.size(); i-- > 0;) out[i] = f(xs[i]);  // any order is allowed
  };
  PsoOptions o;
  o.iterations = 10;
  auto with = minimize_pso(sphere, box(2, -1, 1), o, eval).value();
  auto without = minimize_pso(sphere, box(2, -1, 1), o).value();
  EXPECT_EQ(batches, 11);
  EXPECT_EQ(with.best_position, without.best_position);
}

TEST(Pso, RejectsBadBoundsAndOptions) {
  EXPECT_EQ(minimize_pso(sphere, PsoBounds{{1.0}, {0.0}, {}}, PsoOptions{}).error().where,
            "bounds[0]");
  EXPECT_EQ(minimize_pso(sphere, PsoBounds{{0.0}, {1.0, 2.0}, {}}, PsoOptions{}).error().where,
            "bounds.upper");
  PsoOptions o;
  o.swarm_size = 0;
  EXPECT_EQ(minimize_pso(sphere, box(1, 0, 1), o).error().where, "swarm_size");
  o = PsoOptions{};
  o.max_velocity_fraction = 0;
  EXPECT_EQ(minimize_pso(sphere, box(1, 0, 1), o).error().where, "max_velocity_fraction");
  const PsoObjective never = [](std::span<const double>) { return std::nan(""); };
  EXPECT_EQ(minimize_pso(never, box(1, 0, 1), PsoOptions{}).error().where, "objective");
}

}  // namespace
}  // namespace gyrogate::model::training
