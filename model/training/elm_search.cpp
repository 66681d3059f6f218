#include "model/training/elm_search.hpp"

#include <cmath>
#include <limits>
#include <string>

namespace gyrogate::model::training {

ElmSearchOptions ElmSearchOptions::paper() {
  ElmSearchOptions o;
  o.pso.swarm_size = 20;
  o.pso.iterations = 100;
  o.fitness = Fitness::kTrainingMse;
  return o;
}

Status ElmSearchOptions::validate() const {
  if (min_hidden < 1 || max_hidden > ElmSpec::kMaxHiddenNeurons || min_hidden > max_hidden) {
    return Error{"hidden_neurons bounds",
                 "need 1 <= min <= max <= " + std::to_string(ElmSpec::kMaxHiddenNeurons)};
  }
  if (fitness == Fitness::kHoldout && holdout_every < 2) {
    return Error{"holdout_every", "must be >= 2, got " + std::to_string(holdout_every)};
  }
  if (!(ridge >= 0.0) || !std::isfinite(ridge)) return Error{"ridge", "must be finite and >= 0"};
  return pso.validate();
}

namespace {

struct Split {
  Dataset fit;
  Dataset score;
};

Split interleaved_split(const Dataset& data, int every) {
  Split s;
  const Eigen::Index n = data.size();
  const Eigen::Index held = (n + every - 1) / every;
  s.score.inputs.resize(held, data.inputs.cols());
  s.score.targets.resize(held);
  s.fit.inputs.resize(n - held, data.inputs.cols());
  s.fit.targets.resize(n - held);
  Eigen::Index a = 0, b = 0;
  for (Eigen::Index i = 0; i < n; ++i) {
    if (i % every == 0) {
      s.score.inputs.row(b) = data.inputs.row(i);
      s.score.targets(b++) = data.targets(i);
    } else {
      s.fit.inputs.row(a) = data.inputs.row(i);
      s.fit.targets(a++) = data.targets(i);
    }
  }
  return s;
}

ElmSpec spec_at(std::span<const double> x, const ElmSearchOptions& o) {
  ElmSpec spec;
  spec.hidden_neurons = static_cast<int>(std::lround(x[0]));
  spec.activation = o.activation == ActivationKind::kImproved
                        ? Activation::improved(x[1], x[2], x[3])
                        : Activation::sigmoid();
  spec.seed = o.elm_seed;
  spec.ridge = o.ridge;
  spec.output_bias = o.output_bias;
  spec.residual = o.residual;
  spec.input_group = o.input_group;
  return spec;
}

}  // namespace

Expected<ElmSearchResult> search_elm(const Dataset& train, const InputLayout& layout,
                                     const ElmSearchOptions& options,
                                     const PsoBatchEvaluator& evaluator) {
  if (auto s = options.validate(); !s) return s.error();
  if (train.size() == 0 || train.targets.size() != train.size()) {
    return Error{"training set", "needs at least one sample with a target"};
  }
  Split split;
  if (options.fitness == Fitness::kHoldout) {
    if (train.size() < 2 * options.holdout_every) {
      return Error{"training set", "has " + std::to_string(train.size()) +
                                       " samples: too few for a hold-out split of 1 in " +
                                       std::to_string(options.holdout_every)};
    }
    split = interleaved_split(train, options.holdout_every);
  }
  const Dataset& fit_set = options.fitness == Fitness::kHoldout ? split.fit : train;
  const Dataset& score_set = options.fitness == Fitness::kHoldout ? split.score : train;

  const bool holdout = options.fitness == Fitness::kHoldout;
  const PsoObjective objective = [&](std::span<const double> x) {
    auto fit = fit_elm(fit_set, layout, spec_at(x, options));
    if (!fit) return std::numeric_limits<double>::infinity();
    if (!holdout) return fit.value().training_mse;
    return error_stats(fit.value().model.predict(score_set.inputs), score_set.targets).mse;
  };

  PsoBounds bounds;
  bounds.lower = {static_cast<double>(options.min_hidden)};
  bounds.upper = {static_cast<double>(options.max_hidden)};
  bounds.integer = {true};
  if (options.activation == ActivationKind::kImproved) {
    bounds.lower.insert(bounds.lower.end(), {options.min_a, options.min_b, options.min_c});
    bounds.upper.insert(bounds.upper.end(), {options.max_a, options.max_b, options.max_c});
    bounds.integer.insert(bounds.integer.end(), {false, false, false});
  }
  auto pso = minimize_pso(objective, bounds, options.pso, evaluator);
  if (!pso) return Error{"search: " + pso.error().where, pso.error().what};

  ElmSearchResult r;
  r.best = spec_at(pso.value().best_position, options);
  r.best_fitness_mse = pso.value().best_fitness;
  r.convergence = std::move(pso.value().convergence);
  r.evaluations = pso.value().evaluations;
  return r;
}

}  // namespace gyrogate::model::training
