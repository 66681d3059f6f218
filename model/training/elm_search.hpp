// Particle swarm search of the ELM's hyper-parameters (the paper, section 2.2).
//
// Improved activation: searches (L, a, b, c) in the paper's box (L in [1,20] integer, a and b in
// [0.01, 10], c in [-20, 20]). Standard sigmoid: searches only L (a, b, c are fixed at 1, 0, 1).
// The fitness of a position is the MSE [(deg/s)^2] of the ELM built with it.
//
// Fitness choice. The paper scores a position by its training-set MSE. That rewards the largest
// L the box allows, since a bigger network always fits its own training samples at least as well.
// Our default (Fitness::kHoldout) trains each candidate on 4 of every 5 training samples and
// scores it on the fifth (interleaved, so each recording and each rate is represented in both
// parts); the final model is then refitted on all training samples. The `paper` preset uses the
// training-set MSE, as the paper does.
//
// Note on c: with unregularised least squares the output weights absorb c exactly
// (beta * c is all that matters), so c only changes the fit through the ridge term or when it
// crosses 0. The search still covers it, as the paper's does.
#pragma once

#include <cstdint>
#include <vector>

#include "base/expected.hpp"
#include "model/activation.hpp"
#include "model/elm.hpp"
#include "model/training/dataset.hpp"
#include "model/training/elm_training.hpp"
#include "model/training/pso.hpp"

namespace gyrogate::model::training {

enum class Fitness { kTrainingMse, kHoldout };

struct ElmSearchOptions {
  ActivationKind activation = ActivationKind::kImproved;
  int min_hidden = 1, max_hidden = 20;
  double min_a = 0.01, max_a = 10.0;
  double min_b = 0.01, max_b = 10.0;
  double min_c = -20.0, max_c = 20.0;
  PsoOptions pso;
  Fitness fitness = Fitness::kHoldout;
  int holdout_every = 5;       // with kHoldout: sample i is held out when i % holdout_every == 0
  std::uint64_t elm_seed = 1;  // seed of every candidate's hidden layer
  double ridge = 0.0;
  bool output_bias = true;
  bool residual = false;         // see ElmSpec::residual
  std::vector<int> input_group;  // see ElmSpec::input_group

  // The paper's settings: its bounds, swarm 20, 100 iterations, training-set MSE.
  static ElmSearchOptions paper();
  [[nodiscard]] Status validate() const;
};

struct ElmSearchResult {
  ElmSpec best;                     // L, activation (a, b, c), seed, ridge, output bias
  double best_fitness_mse = 0.0;    // (deg/s)^2, by the chosen fitness
  std::vector<double> convergence;  // best fitness per iteration, entry 0 after initialisation
  int evaluations = 0;
};

[[nodiscard]] Expected<ElmSearchResult> search_elm(const Dataset& train, const InputLayout& layout,
                                                   const ElmSearchOptions& options,
                                                   const PsoBatchEvaluator& evaluator = {});

}  // namespace gyrogate::model::training
