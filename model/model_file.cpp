#include "model/model_file.hpp"

#include <cmath>
#include <set>
#include <string>

#include <nlohmann/json.hpp>

namespace gyrogate::model {

using Json = nlohmann::ordered_json;

const AxisModel* ModelFile::find(std::string_view axis) const {
  for (const AxisModel& a : axes) {
    if (a.axis == axis) return &a;
  }
  return nullptr;
}

namespace {

Json vector_json(const Eigen::VectorXd& v) {
  Json j = Json::array();
  for (Eigen::Index i = 0; i < v.size(); ++i) j.push_back(v(i));
  return j;
}

Json axis_json(const AxisModel& axis) {
  Json j;
  j["axis"] = axis.axis;
  if (!axis.elm) {
    j["kind"] = "bypass";
    return j;
  }
  const ElmModel& m = *axis.elm;
  j["kind"] = "elm";
  j["input"] = {{"delay_taps", m.layout.delay_taps}, {"temperature", m.layout.temperature}};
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
  const TrainingSummary& t = axis.training;
  j["training"] = {{"method", t.method},
                   {"samples", t.samples},
                   {"mse_dps2", t.mse_dps2},
                   {"mae_dps", t.mae_dps},
                   {"fitness_mse_dps2", t.fitness_mse_dps2},
                   {"convergence_mse_dps2", t.convergence_mse_dps2},
                   {"notes", t.notes}};
  return j;
}

// Reads one JSON object, tracking the path for error messages and the keys it consumed.
class Reader {
 public:
  Reader(const Json& object, std::string path) : object_(&object), path_(std::move(path)) {}

  [[nodiscard]] std::string at(std::string_view key) const {
    return path_.empty() ? std::string(key) : path_ + "." + std::string(key);
  }

  Expected<const Json*> field(std::string_view key, Json::value_t type,
                              std::string_view type_name) {
    seen_.insert(std::string(key));
    const auto it = object_->find(key);
    if (it == object_->end()) return Error{at(key), "missing"};
    const bool matches = type == Json::value_t::number_float
                             ? it->is_number()
                             : (type == Json::value_t::number_unsigned ? it->is_number_unsigned()
                                                                       : it->type() == type);
    if (!matches) return Error{at(key), "must be " + std::string(type_name)};
    return &*it;
  }

  Expected<double> number(std::string_view key) {
    auto f = field(key, Json::value_t::number_float, "a number");
    if (!f) return f.error();
    const double v = f.value()->get<double>();
    if (!std::isfinite(v)) return Error{at(key), "must be finite"};
    return v;
  }
  Expected<std::string> string(std::string_view key) {
    auto f = field(key, Json::value_t::string, "a string");
    if (!f) return f.error();
    return f.value()->get<std::string>();
  }
  Expected<bool> boolean(std::string_view key) {
    auto f = field(key, Json::value_t::boolean, "true or false");
    if (!f) return f.error();
    return f.value()->get<bool>();
  }
  Expected<std::uint64_t> unsigned_integer(std::string_view key) {
    auto f = field(key, Json::value_t::number_unsigned, "a non-negative integer");
    if (!f) return f.error();
    return f.value()->get<std::uint64_t>();
  }
  // An array of `size` finite numbers (any size when size < 0).
  Expected<Eigen::VectorXd> vector(std::string_view key, Eigen::Index size) {
    auto f = field(key, Json::value_t::array, "an array of numbers");
    if (!f) return f.error();
    return read_vector(*f.value(), at(key), size);
  }
  Expected<Reader> object(std::string_view key) {
    auto f = field(key, Json::value_t::object, "an object");
    if (!f) return f.error();
    return Reader(*f.value(), at(key));
  }

  // Fails on the first key that no field() asked for.
  [[nodiscard]] Status no_unknown_keys() const {
    for (const auto& [key, value] : object_->items()) {
      if (!seen_.count(key)) return Error{at(key), "unknown key"};
    }
    return Done{};
  }

  static Expected<Eigen::VectorXd> read_vector(const Json& array, const std::string& path,
                                               Eigen::Index size) {
    if (!array.is_array()) return Error{path, "must be an array of numbers"};
    if (size >= 0 && static_cast<Eigen::Index>(array.size()) != size) {
      return Error{path, "must have " + std::to_string(size) + " entries, has " +
                             std::to_string(array.size())};
    }
    Eigen::VectorXd v(static_cast<Eigen::Index>(array.size()));
    for (std::size_t i = 0; i < array.size(); ++i) {
      const std::string item = path + "[" + std::to_string(i) + "]";
      if (!array[i].is_number()) return Error{item, "must be a number"};
      v(static_cast<Eigen::Index>(i)) = array[i].get<double>();
      if (!std::isfinite(v(static_cast<Eigen::Index>(i)))) return Error{item, "must be finite"};
    }
    return v;
  }

 private:
  const Json* object_;  // not owned: the parsed document outlives every Reader
  std::string path_;
  std::set<std::string> seen_;
};

// Unwraps an Expected into `out`, or returns its error from the enclosing function.
#define GYROGATE_READ(out, expr)      \
  do {                                \
    auto read_ = (expr);              \
    if (!read_) return read_.error(); \
    (out) = std::move(read_).value(); \
  } while (false)

// Declares `Reader& name` for the sub-object `key` of `parent`, or returns its error.
#define GYROGATE_OBJECT(name, parent, key)          \
  auto name##_result = (parent).object(key);        \
  if (!name##_result) return name##_result.error(); \
  Reader& name = name##_result.value()

Expected<TrainingSummary> read_training(Reader& r) {
  TrainingSummary t;
  GYROGATE_READ(t.method, r.string("method"));
  GYROGATE_READ(t.samples, r.unsigned_integer("samples"));
  GYROGATE_READ(t.mse_dps2, r.number("mse_dps2"));
  GYROGATE_READ(t.mae_dps, r.number("mae_dps"));
  GYROGATE_READ(t.fitness_mse_dps2, r.number("fitness_mse_dps2"));
  Eigen::VectorXd convergence;
  GYROGATE_READ(convergence, r.vector("convergence_mse_dps2", -1));
  t.convergence_mse_dps2.assign(convergence.data(), convergence.data() + convergence.size());
  GYROGATE_READ(t.notes, r.string("notes"));
  if (auto s = r.no_unknown_keys(); !s) return s.error();
  return t;
}

Expected<ElmModel> read_elm(Reader& r) {
  ElmModel m;
  GYROGATE_OBJECT(input, r, "input");
  std::uint64_t taps = 0;
  GYROGATE_READ(taps, input.unsigned_integer("delay_taps"));
  if (taps < 1 || taps > static_cast<std::uint64_t>(InputLayout::kMaxDelayTaps)) {
    return Error{input.at("delay_taps"), "must be in [1, " +
                                             std::to_string(InputLayout::kMaxDelayTaps) +
                                             "], got " + std::to_string(taps)};
  }
  m.layout.delay_taps = static_cast<int>(taps);
  GYROGATE_READ(m.layout.temperature, input.boolean("temperature"));
  if (auto s = input.no_unknown_keys(); !s) return s.error();
  if (auto s = m.layout.validate(); !s) return Error{input.at(s.error().where), s.error().what};

  GYROGATE_OBJECT(act, r, "activation");
  std::string kind;
  GYROGATE_READ(kind, act.string("kind"));
  if (!parse_activation_kind(kind, &m.activation.kind)) {
    return Error{act.at("kind"), "unknown activation '" + kind + "' (known: sigmoid, improved)"};
  }
  GYROGATE_READ(m.activation.a, act.number("a"));
  GYROGATE_READ(m.activation.b, act.number("b"));
  GYROGATE_READ(m.activation.c, act.number("c"));
  if (auto s = act.no_unknown_keys(); !s) return s.error();

  const Eigen::Index d = m.layout.dimension();
  GYROGATE_OBJECT(norm, r, "normalisation");
  GYROGATE_READ(m.normalisation.input_offset, norm.vector("input_offset", d));
  GYROGATE_READ(m.normalisation.input_scale, norm.vector("input_scale", d));
  GYROGATE_READ(m.normalisation.target_offset, norm.number("target_offset"));
  GYROGATE_READ(m.normalisation.target_scale, norm.number("target_scale"));
  if (auto s = norm.no_unknown_keys(); !s) return s.error();

  GYROGATE_READ(m.output_weights, r.vector("output_weights", -1));
  const Eigen::Index l = m.output_weights.size();
  if (l < 1 || l > ElmModel::kMaxHiddenNeurons) {
    return Error{r.at("output_weights"), "must have 1 to " +
                                             std::to_string(ElmModel::kMaxHiddenNeurons) +
                                             " entries, has " + std::to_string(l)};
  }
  const Json* rows = nullptr;
  GYROGATE_READ(rows, r.field("input_weights", Json::value_t::array, "an array of rows"));
  if (static_cast<Eigen::Index>(rows->size()) != l) {
    return Error{r.at("input_weights"), "must have " + std::to_string(l) +
                                            " rows (one per output weight), has " +
                                            std::to_string(rows->size())};
  }
  m.input_weights.resize(l, d);
  for (Eigen::Index i = 0; i < l; ++i) {
    Eigen::VectorXd row;
    GYROGATE_READ(row,
                  Reader::read_vector((*rows)[static_cast<std::size_t>(i)],
                                      r.at("input_weights") + "[" + std::to_string(i) + "]", d));
    m.input_weights.row(i) = row.transpose();
  }
  GYROGATE_READ(m.hidden_biases, r.vector("hidden_biases", l));
  GYROGATE_READ(m.has_output_bias, r.boolean("has_output_bias"));
  GYROGATE_READ(m.output_bias, r.number("output_bias"));
  GYROGATE_READ(m.residual, r.boolean("residual"));
  GYROGATE_READ(m.seed, r.unsigned_integer("seed"));
  GYROGATE_READ(m.ridge, r.number("ridge"));
  if (auto s = m.validate(); !s) return Error{r.at(s.error().where), s.error().what};
  return m;
}

Expected<AxisModel> read_axis(const Json& j, const std::string& path) {
  if (!j.is_object()) return Error{path, "must be an object"};
  Reader r(j, path);
  AxisModel axis;
  GYROGATE_READ(axis.axis, r.string("axis"));
  if (axis.axis.empty()) return Error{r.at("axis"), "must not be empty"};
  std::string kind;
  GYROGATE_READ(kind, r.string("kind"));
  if (kind == "elm") {
    ElmModel m;
    GYROGATE_READ(m, read_elm(r));
    axis.elm = std::move(m);
    GYROGATE_OBJECT(training, r, "training");
    GYROGATE_READ(axis.training, read_training(training));
  } else if (kind != "bypass") {
    return Error{r.at("kind"), "unknown model kind '" + kind + "' (known: elm, bypass)"};
  }
  if (auto s = r.no_unknown_keys(); !s) return s.error();
  return axis;
}

}  // namespace

std::string to_json(const ModelFile& file) {
  Json j;
  j["format"] = kModelFormat;
  j["schema_version"] = kModelSchemaVersion;
  Json axes = Json::array();
  for (const AxisModel& a : file.axes) axes.push_back(axis_json(a));
  j["axes"] = std::move(axes);
  return j.dump(2) + "\n";
}

Expected<ModelFile> parse_model_file(std::string_view text) {
  Json j;
  try {
    j = Json::parse(text.begin(), text.end());
  } catch (const Json::exception& e) {  // syntax errors, and numbers beyond double's range
    return Error{"(file)", std::string("not valid JSON: ") + e.what()};
  }
  if (!j.is_object()) return Error{"(file)", "must be a JSON object"};
  Reader r(j, "");
  std::string format;
  GYROGATE_READ(format, r.string("format"));
  if (format != kModelFormat) {
    return Error{"format", "must be '" + std::string(kModelFormat) + "', got '" + format + "'"};
  }
  std::uint64_t version = 0;
  GYROGATE_READ(version, r.unsigned_integer("schema_version"));
  if (version != static_cast<std::uint64_t>(kModelSchemaVersion)) {
    return Error{"schema_version", "version " + std::to_string(version) +
                                       " is not supported (this build reads version " +
                                       std::to_string(kModelSchemaVersion) + ")"};
  }
  const Json* axes = nullptr;
  GYROGATE_READ(axes, r.field("axes", Json::value_t::array, "an array of axis models"));
  if (axes->empty()) return Error{"axes", "must hold at least one axis"};
  if (auto s = r.no_unknown_keys(); !s) return s.error();

  ModelFile file;
  std::set<std::string> names;
  for (std::size_t i = 0; i < axes->size(); ++i) {
    AxisModel axis;
    const std::string path = "axes[" + std::to_string(i) + "]";
    GYROGATE_READ(axis, read_axis((*axes)[i], path));
    if (!names.insert(axis.axis).second) {
      return Error{path + ".axis", "axis '" + axis.axis + "' appears twice"};
    }
    file.axes.push_back(std::move(axis));
  }
  return file;
}

}  // namespace gyrogate::model
