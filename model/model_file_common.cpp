#include "model/model_file_common.hpp"

namespace gyrogate::model {

Json vector_json(const Eigen::VectorXd& v) {
  Json j = Json::array();
  for (Eigen::Index i = 0; i < v.size(); ++i) j.push_back(v(i));
  return j;
}

std::string document_text(const Json& document) { return document.dump(2) + "\n"; }

void elm_body_json(Json& j, const ElmModel& m) {
  j["activation"] = {{"kind", std::string(to_string(m.activation.kind))},
                     {"a", m.activation.a},
                     {"b", m.activation.b},
                     {"c", m.activation.c}};
  j["normalisation"] = {{"input_offset", vector_json(m.normalisation.input_offset)},
                        {"input_scale", vector_json(m.normalisation.input_scale)},
                        {"target_offset", m.normalisation.target_offset},
                        {"target_scale", m.normalisation.target_scale}};
  Json rows = Json::array();
  for (Eigen::Index i = 0; i < m.input_weights.rows(); ++i) {
    rows.push_back(vector_json(m.input_weights.row(i).transpose()));
  }
  j["input_weights"] = std::move(rows);
  j["hidden_biases"] = vector_json(m.hidden_biases);
  j["output_weights"] = vector_json(m.output_weights);
  j["has_output_bias"] = m.has_output_bias;
  j["output_bias"] = m.output_bias;
  j["residual"] = m.residual;
  j["seed"] = m.seed;
  j["ridge"] = m.ridge;
}

Json training_json(const TrainingSummary& t) {
  return {{"method", t.method},
          {"samples", t.samples},
          {"mse_dps2", t.mse_dps2},
          {"mae_dps", t.mae_dps},
          {"fitness_mse_dps2", t.fitness_mse_dps2},
          {"convergence_mse_dps2", t.convergence_mse_dps2},
          {"notes", t.notes}};
}

Status read_header(JsonReader& r, int expected) {
  std::string format;
  if (!r.string("format", format)) return r.error();
  if (format != kModelFormat) {
    return Error{"format", "must be '" + std::string(kModelFormat) + "', got '" + format + "'"};
  }
  std::uint64_t version = 0;
  if (!r.unsigned_integer("schema_version", version)) return r.error();
  if (version != static_cast<std::uint64_t>(expected)) {
    return Error{"schema_version", "version " + std::to_string(version) +
                                       " is not supported (this build reads version " +
                                       std::to_string(expected) + ")"};
  }
  return Done{};
}

Expected<ElmModel> read_elm_body(JsonReader& r, const InputLayout& layout) {
  ElmModel m;
  m.layout = layout;
  std::optional<JsonReader> act = r.object("activation");
  if (!act) return r.error();
  std::string kind;
  if (!act->string("kind", kind)) return act->error();
  if (!parse_activation_kind(kind, &m.activation.kind)) {
    return Error{act->at("kind"), "unknown activation '" + kind + "' (known: sigmoid, improved)"};
  }
  act->number("a", m.activation.a);
  act->number("b", m.activation.b);
  act->number("c", m.activation.c);
  if (auto s = act->finish(); !s) return s.error();

  const Eigen::Index d = m.layout.dimension();
  std::optional<JsonReader> norm = r.object("normalisation");
  if (!norm) return r.error();
  norm->vector("input_offset", d, m.normalisation.input_offset);
  norm->vector("input_scale", d, m.normalisation.input_scale);
  norm->number("target_offset", m.normalisation.target_offset);
  norm->number("target_scale", m.normalisation.target_scale);
  if (auto s = norm->finish(); !s) return s.error();

  if (!r.vector("output_weights", -1, m.output_weights)) return r.error();
  const Eigen::Index l = m.output_weights.size();
  if (l < 1 || l > ElmModel::kMaxHiddenNeurons) {
    return Error{r.at("output_weights"), "must have 1 to " +
                                             std::to_string(ElmModel::kMaxHiddenNeurons) +
                                             " entries, has " + std::to_string(l)};
  }
  const Json* rows = nullptr;
  if (!r.field("input_weights", Json::value_t::array, "an array of rows", rows)) return r.error();
  if (static_cast<Eigen::Index>(rows->size()) != l) {
    return Error{r.at("input_weights"), "must have " + std::to_string(l) +
                                            " rows (one per output weight), has " +
                                            std::to_string(rows->size())};
  }
  m.input_weights.resize(l, d);
  for (Eigen::Index i = 0; i < l; ++i) {
    Eigen::VectorXd row;
    const std::string at = r.at("input_weights") + "[" + std::to_string(i) + "]";
    if (!r.take(read_number_array((*rows)[static_cast<std::size_t>(i)], at, d), row)) {
      return r.error();
    }
    m.input_weights.row(i) = row.transpose();
  }
  r.vector("hidden_biases", l, m.hidden_biases);
  r.boolean("has_output_bias", m.has_output_bias);
  r.number("output_bias", m.output_bias);
  r.boolean("residual", m.residual);
  r.unsigned_integer("seed", m.seed);
  r.number("ridge", m.ridge);
  if (!r.ok()) return r.error();
  if (auto s = m.validate(); !s) return Error{r.at(s.error().where), s.error().what};
  return m;
}

Expected<TrainingSummary> read_training(JsonReader& r) {
  TrainingSummary t;
  Eigen::VectorXd convergence;
  r.string("method", t.method);
  r.unsigned_integer("samples", t.samples);
  r.number("mse_dps2", t.mse_dps2);
  r.number("mae_dps", t.mae_dps);
  r.number("fitness_mse_dps2", t.fitness_mse_dps2);
  r.vector("convergence_mse_dps2", -1, convergence);
  r.string("notes", t.notes);
  if (auto s = r.finish(); !s) return s.error();
  t.convergence_mse_dps2.assign(convergence.data(), convergence.data() + convergence.size());
  return t;
}

}  // namespace gyrogate::model
