// Refinement of a trained ELM with Ceres: the output weights (and bias), optionally jointly with
// the activation's a and b, under a robust loss.
//
// Residuals are in normalised target units: r_j = t_j - (bias + sum_i beta_i g(z_ji)), one per
// training sample, with z the fixed pre-activations w_i . x_j + b_i. Jacobians come from Ceres'
// automatic differentiation (DynamicAutoDiffCostFunction) through the same activation template
// that inference uses.
//
// Robust losses: model/training/robust_loss.hpp; the scale defaults to the one computed there
// from the closed-form solution's residuals.
//
// The activation's c is never freed: the output weights absorb it exactly (only beta_i * c enters
// the output), so freeing it would add a direction along which the cost is flat. Joint refinement
// frees a and b, and needs the improved activation.
#pragma once

#include <string>

#include "base/expected.hpp"
#include "model/elm.hpp"
#include "model/training/dataset.hpp"
#include "model/training/elm_training.hpp"
#include "model/training/robust_loss.hpp"

namespace gyrogate::model::training {

struct RefineOptions {
  RobustLoss loss = RobustLoss::kHuber;
  double loss_scale = 0.0;         // > 0: fixed scale (normalised units); 0: from the MAD
  bool refine_activation = false;  // also free a and b (improved activation only)
  int max_iterations = 100;
  double function_tolerance = 1e-15;
  double gradient_tolerance = 1e-15;
  double parameter_tolerance = 1e-14;
};

struct RefineSummary {
  double initial_cost = 0.0;  // Ceres cost, 0.5 * sum rho(r^2), normalised units
  double final_cost = 0.0;
  double loss_scale = 0.0;  // the scale used, normalised target units (0 for squared loss)
  int iterations = 0;
  std::string termination;  // Ceres' termination type and message
};

// Refines `model` in place on `train`. On failure (Ceres reports failure, the result is not
// finite, or options are invalid) `model` is left exactly as it was.
[[nodiscard]] Expected<RefineSummary> refine_elm(ElmModel& model, const Dataset& train,
                                                 const RefineOptions& options);

}  // namespace gyrogate::model::training
