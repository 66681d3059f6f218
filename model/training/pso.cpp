#include "model/training/pso.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "model/training/random.hpp"

namespace gyrogate::model::training {

Status PsoOptions::validate() const {
  if (swarm_size < 1) return Error{"swarm_size", "must be >= 1, got " + std::to_string(swarm_size)};
  if (iterations < 0) return Error{"iterations", "must be >= 0, got " + std::to_string(iterations)};
  if (!std::isfinite(inertia) || !std::isfinite(cognitive) || !std::isfinite(social) ||
      cognitive < 0 || social < 0) {
    return Error{"inertia/cognitive/social", "must be finite; c1 and c2 non-negative"};
  }
  if (!(max_velocity_fraction > 0.0 && max_velocity_fraction <= 1.0)) {
    return Error{"max_velocity_fraction",
                 "must be in (0, 1], got " + std::to_string(max_velocity_fraction)};
  }
  return Done{};
}

namespace {

Status validate_bounds(const PsoBounds& b) {
  const std::size_t d = b.lower.size();
  if (d == 0) return Error{"bounds", "need at least one dimension"};
  if (b.upper.size() != d) return Error{"bounds.upper", "size differs from bounds.lower"};
  if (!b.integer.empty() && b.integer.size() != d) {
    return Error{"bounds.integer", "must be empty or have one flag per dimension"};
  }
  for (std::size_t i = 0; i < d; ++i) {
    if (!std::isfinite(b.lower[i]) || !std::isfinite(b.upper[i]) || b.lower[i] > b.upper[i]) {
      return Error{"bounds[" + std::to_string(i) + "]", "needs finite lower <= upper, got [" +
                                                            std::to_string(b.lower[i]) + ", " +
                                                            std::to_string(b.upper[i]) + "]"};
    }
  }
  return Done{};
}

void serial_evaluate(const PsoObjective& f, std::span<const std::vector<double>> positions,
                     std::span<double> values) {
  for (std::size_t i = 0; i < positions.size(); ++i) values[i] = f(positions[i]);
}

}  // namespace

Expected<PsoResult> minimize_pso(const PsoObjective& objective, const PsoBounds& bounds,
                                 const PsoOptions& options, const PsoBatchEvaluator& evaluator) {
  if (auto s = validate_bounds(bounds); !s) return s.error();
  if (auto s = options.validate(); !s) return s.error();
  const std::size_t d = bounds.lower.size();
  const std::size_t n = static_cast<std::size_t>(options.swarm_size);
  const auto is_integer = [&](std::size_t j) {
    return !bounds.integer.empty() && bounds.integer[j];
  };
  const auto evaluate = evaluator ? evaluator : PsoBatchEvaluator(serial_evaluate);
  const double inf = std::numeric_limits<double>::infinity();

  Random rng(options.seed);
  std::vector<std::vector<double>> x(n, std::vector<double>(d));
  std::vector<std::vector<double>> v(n, std::vector<double>(d));
  std::vector<double> vmax(d);
  for (std::size_t j = 0; j < d; ++j) {
    vmax[j] = options.max_velocity_fraction * (bounds.upper[j] - bounds.lower[j]);
  }
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = 0; j < d; ++j) {
      x[i][j] = rng.uniform(bounds.lower[j], bounds.upper[j]);
      v[i][j] = rng.uniform(-vmax[j], vmax[j]);
    }
  }

  // The objective sees rounded integer dimensions.
  std::vector<std::vector<double>> evaluated(n, std::vector<double>(d));
  std::vector<double> values(n);
  PsoResult result;
  const auto evaluate_swarm = [&] {
    for (std::size_t i = 0; i < n; ++i) {
      for (std::size_t j = 0; j < d; ++j) {
        evaluated[i][j] = is_integer(j) ? std::round(x[i][j]) : x[i][j];
      }
    }
    evaluate(objective, evaluated, values);
    for (double& f : values) {
      if (!std::isfinite(f)) f = inf;
    }
    result.evaluations += static_cast<int>(n);
  };

  evaluate_swarm();
  std::vector<std::vector<double>> personal_best = evaluated;
  std::vector<double> personal_best_value = values;
  std::size_t g =
      static_cast<std::size_t>(std::min_element(values.begin(), values.end()) - values.begin());
  std::vector<double> global_best = evaluated[g];
  double global_best_value = values[g];
  result.convergence.push_back(global_best_value);

  for (int it = 0; it < options.iterations; ++it) {
    for (std::size_t i = 0; i < n; ++i) {
      for (std::size_t j = 0; j < d; ++j) {
        const double r1 = rng.uniform();
        const double r2 = rng.uniform();
        double vel = options.inertia * v[i][j] +
                     options.cognitive * r1 * (personal_best[i][j] - x[i][j]) +
                     options.social * r2 * (global_best[j] - x[i][j]);
        vel = std::clamp(vel, -vmax[j], vmax[j]);
        double pos = x[i][j] + vel;
        if (pos < bounds.lower[j] || pos > bounds.upper[j]) {
          pos = std::clamp(pos, bounds.lower[j], bounds.upper[j]);
          vel = 0.0;
        }
        x[i][j] = pos;
        v[i][j] = vel;
      }
    }
    evaluate_swarm();
    for (std::size_t i = 0; i < n; ++i) {
      if (values[i] < personal_best_value[i]) {
        personal_best_value[i] = values[i];
        personal_best[i] = evaluated[i];
        if (values[i] < global_best_value) {
          global_best_value = values[i];
          global_best = evaluated[i];
        }
      }
    }
    result.convergence.push_back(global_best_value);
  }
  if (!std::isfinite(global_best_value)) {
    return Error{"objective", "no position gave a finite value"};
  }
  result.best_position = global_best;
  result.best_fitness = global_best_value;
  return result;
}

}  // namespace gyrogate::model::training
