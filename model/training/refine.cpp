#include "model/training/refine.hpp"

#include <algorithm>
#include <cmath>
#include <memory>
#include <vector>

#include <ceres/ceres.h>

#include "model/activation.hpp"
#include "model/training/ceres_solve.hpp"

namespace gyrogate::model::training {

namespace {

// Residual of one training sample. Parameter blocks: [0] beta (L), [1] activation (a, b),
// [2] output bias (1, only when the model has one).
struct SampleResidual {
  const double* z;  // L pre-activations of this sample, owned by the caller's matrix
  int hidden;
  double target;
  double c;
  bool has_bias;

  template <typename T>
  bool operator()(T const* const* params, T* residual) const {
    const T* beta = params[0];
    const T& a = params[1][0];
    const T& b = params[1][1];
    T y = has_bias ? params[2][0] : T(0.0);
    for (int i = 0; i < hidden; ++i) {
      y += beta[i] * improved_activation(T(z[i]), a, b, T(c));
    }
    residual[0] = T(target) - y;
    return true;
  }
};

}  // namespace

Expected<RefineSummary> refine_elm(ElmModel& model, const Dataset& train,
                                   const RefineOptions& options) {
  if (auto s = model.validate(); !s) return Error{"model." + s.error().where, s.error().what};
  if (train.size() == 0 || train.targets.size() != train.size() ||
      train.inputs.cols() != model.layout.dimension()) {
    return Error{"training set", "needs samples with targets and the model's input layout"};
  }
  if (options.refine_activation && model.activation.kind != ActivationKind::kImproved) {
    return Error{"refine_activation", "needs the improved activation (the sigmoid has no a, b)"};
  }
  if (!(options.loss_scale >= 0.0) || !std::isfinite(options.loss_scale)) {
    return Error{"loss_scale", "must be finite and >= 0"};
  }
  if (options.max_iterations < 1) return Error{"max_iterations", "must be >= 1"};

  const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> z =
      model.pre_activations(train.inputs);
  const Eigen::VectorXd t = network_targets(model, train);
  const int l = model.hidden_neurons();

  // Parameters, copied so that a failure leaves the model untouched. A sigmoid model is the
  // improved activation at a = 1, b = 0, c = 1, which the residual evaluates the same way.
  std::vector<double> beta(model.output_weights.data(), model.output_weights.data() + l);
  double act[2] = {model.activation.a, model.activation.b};
  double bias = model.output_bias;

  RefineSummary summary;
  if (options.loss != RobustLoss::kSquared) {
    summary.loss_scale = options.loss_scale;
    if (summary.loss_scale == 0.0) {
      const Eigen::VectorXd initial = hidden_layer(model, train.inputs) * model.output_weights;
      const Eigen::VectorXd r = t - (initial.array() + model.output_bias).matrix();
      summary.loss_scale = default_loss_scale(options.loss, robust_sigma(r));
    }
  }

  ceres::Problem::Options problem_options;
  problem_options.loss_function_ownership = ceres::TAKE_OWNERSHIP;
  ceres::Problem problem(problem_options);
  for (Eigen::Index j = 0; j < train.size(); ++j) {
    auto* cost = new ceres::DynamicAutoDiffCostFunction<SampleResidual, 8>(
        new SampleResidual{z.row(j).data(), l, t(j), model.activation.c, model.has_output_bias});
    cost->AddParameterBlock(l);
    cost->AddParameterBlock(2);
    if (model.has_output_bias) cost->AddParameterBlock(1);
    cost->SetNumResiduals(1);
    ceres::LossFunction* loss = make_ceres_loss(options.loss, summary.loss_scale);
    std::vector<double*> blocks = {beta.data(), act};
    if (model.has_output_bias) blocks.push_back(&bias);
    problem.AddResidualBlock(cost, loss, blocks);
  }
  if (!options.refine_activation) problem.SetParameterBlockConstant(act);

  const auto solved =
      solve_dense(problem, {options.max_iterations, options.function_tolerance,
                            options.gradient_tolerance, options.parameter_tolerance});
  if (!solved) return solved.error();
  summary.initial_cost = solved.value().initial_cost;
  summary.final_cost = solved.value().final_cost;
  summary.iterations = solved.value().iterations;
  summary.termination = solved.value().termination;
  ElmModel refined = model;
  refined.output_weights = Eigen::Map<const Eigen::VectorXd>(beta.data(), l);
  refined.output_bias = model.has_output_bias ? bias : 0.0;
  refined.activation.a = act[0];
  refined.activation.b = act[1];
  if (auto s = refined.validate(); !s) {
    return Error{"ceres", "refinement produced an invalid model (" + s.error().message() + ")"};
  }
  model = std::move(refined);
  return summary;
}

}  // namespace gyrogate::model::training
