#include "model/training/trainer.hpp"

#include <sstream>

namespace gyrogate::model::training {

Expected<TrainReport> train_axis(const Dataset& train, const TrainOptions& options,
                                 const PsoBatchEvaluator& evaluator) {
  auto search = search_elm(train, options.layout, options.search, evaluator);
  if (!search) return search.error();
  auto model = train_elm(train, options.layout, search.value().best);
  if (!model) return model.error();

  TrainReport report{std::move(model).value(), std::move(search).value(), std::nullopt, {}, {}};
  if (options.refine) {
    auto refined = refine_elm(report.model, train, *options.refine);
    if (!refined) return Error{"refine: " + refined.error().where, refined.error().what};
    report.refine = refined.value();
  }
  report.training_error = error_stats(report.model.predict(train.inputs), train.targets);

  TrainingSummary& s = report.summary;
  s.method = options.method;
  s.samples = static_cast<std::uint64_t>(train.size());
  s.mse_dps2 = report.training_error.mse;
  s.mae_dps = report.training_error.mae;
  s.fitness_mse_dps2 = report.search.best_fitness_mse;
  s.convergence_mse_dps2 = report.search.convergence;
  std::ostringstream notes;
  notes << "pso swarm " << options.search.pso.swarm_size << ", iterations "
        << options.search.pso.iterations << ", seed " << options.search.pso.seed << ", fitness "
        << (options.search.fitness == Fitness::kHoldout
                ? "hold-out 1 in " + std::to_string(options.search.holdout_every)
                : std::string("training-set MSE"));
  if (report.refine) {
    notes << "; ceres " << to_string(options.refine->loss) << " loss, scale "
          << report.refine->loss_scale
          << (options.refine->refine_activation ? ", a and b free" : "");
  }
  s.notes = notes.str();
  return report;
}

}  // namespace gyrogate::model::training
