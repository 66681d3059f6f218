// The whole training of one axis: PSO search of (L, a, b, c), the final ELM on all training
// samples, and the optional Ceres refinement, summarised for the model file.
#pragma once

#include <optional>
#include <string>

#include "model/elm.hpp"
#include "model/model_file.hpp"
#include "model/training/dataset.hpp"
#include "model/training/elm_search.hpp"
#include "model/training/elm_training.hpp"
#include "model/training/refine.hpp"

namespace gyrogate::model::training {

struct TrainOptions {
  InputLayout layout;
  ElmSearchOptions search = ElmSearchOptions::paper();
  std::optional<RefineOptions> refine;  // nullopt: closed-form output weights only
  std::string method = "improved-elm";  // recorded in the model file
};

struct TrainReport {
  ElmModel model;
  ElmSearchResult search;
  std::optional<RefineSummary> refine;
  ErrorStats training_error;  // of the final model on the training set [deg/s]
  TrainingSummary summary;
};

[[nodiscard]] Expected<TrainReport> train_axis(const Dataset& train, const TrainOptions& options,
                                               const PsoBatchEvaluator& evaluator = {});

}  // namespace gyrogate::model::training
