// Particle swarm optimisation (minimisation) over a box, with optional integer dimensions.
//
//   V = w V + c1 r1 (Pbest - X) + c2 r2 (Gbest - X),  X = X + V   (the paper's eqs. 4-5)
//
// r1, r2 are drawn per particle and per dimension from U[0,1]. Velocities are clamped to
// +-max_velocity_fraction of each dimension's range; a position that leaves the box is put back
// on the bound and its velocity in that dimension is zeroed. Integer dimensions move continuously
// and are rounded to the nearest integer when the objective is evaluated (and in the result).
// A non-finite objective value counts as +infinity. Deterministic for a given seed.
#pragma once

#include <cstdint>
#include <functional>
#include <span>
#include <vector>

#include "base/expected.hpp"

namespace gyrogate::model::training {

struct PsoBounds {
  std::vector<double> lower;
  std::vector<double> upper;
  std::vector<bool> integer;  // empty, or one flag per dimension
};

struct PsoOptions {
  int swarm_size = 20;
  int iterations = 100;
  // The paper gives no values for w, c1, c2: these are Clerc and Kennedy's constriction-equivalent
  // constants, the usual default (w = 0.7298, c1 = c2 = 1.49618).
  double inertia = 0.7298;
  double cognitive = 1.49618;
  double social = 1.49618;
  double max_velocity_fraction = 0.2;  // of each dimension's range, in (0, 1]
  std::uint64_t seed = 1;

  [[nodiscard]] Status validate() const;
};

// Objective: f(x) for a position of bounds.lower.size() dimensions (integer ones rounded).
using PsoObjective = std::function<double(std::span<const double>)>;

// Evaluates positions[i] into values[i] for every i. The default runs them one after the other;
// a caller may pass one that spreads the work over threads (the model library starts none). It
// must call the objective exactly once per position and may do so in any order.
using PsoBatchEvaluator =
    std::function<void(const PsoObjective& objective,
                       std::span<const std::vector<double>> positions, std::span<double> values)>;

struct PsoResult {
  std::vector<double> best_position;  // integer dimensions rounded
  double best_fitness = 0.0;
  // Best fitness after initialisation (entry 0) and after each iteration (entries 1..iterations).
  std::vector<double> convergence;
  int evaluations = 0;
};

// Fails on inconsistent bounds (sizes, lower > upper, non-finite) or invalid options, or when
// every evaluation was non-finite.
[[nodiscard]] Expected<PsoResult> minimize_pso(const PsoObjective& objective,
                                               const PsoBounds& bounds, const PsoOptions& options,
                                               const PsoBatchEvaluator& evaluator = {});

}  // namespace gyrogate::model::training
