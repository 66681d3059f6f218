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

// Every key of an ELM from "activation" on, in the fixed order of the file.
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
  elm_body_json(j, m);
  j["training"] = training_json(axis.training);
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

  // Whether the object has `key` (an optional field; reading it marks it seen).
  [[nodiscard]] bool has(std::string_view key) const { return object_->contains(key); }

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

Expected<ElmModel> read_elm_body(Reader& r, const InputLayout& layout);

// A schema-1 axis' ELM: "input" then the body.
Expected<ElmModel> read_elm(Reader& r) {
  InputLayout layout;
  GYROGATE_OBJECT(input, r, "input");
  std::uint64_t taps = 0;
  GYROGATE_READ(taps, input.unsigned_integer("delay_taps"));
  if (taps < 1 || taps > static_cast<std::uint64_t>(InputLayout::kMaxDelayTaps)) {
    return Error{input.at("delay_taps"), "must be in [1, " +
                                             std::to_string(InputLayout::kMaxDelayTaps) +
                                             "], got " + std::to_string(taps)};
  }
  layout.delay_taps = static_cast<int>(taps);
  GYROGATE_READ(layout.temperature, input.boolean("temperature"));
  if (auto s = input.no_unknown_keys(); !s) return s.error();
  if (auto s = layout.validate(); !s) return Error{input.at(s.error().where), s.error().what};
  return read_elm_body(r, layout);
}

// Every key from "activation" on, for an ELM of `layout`.
Expected<ElmModel> read_elm_body(Reader& r, const InputLayout& layout) {
  ElmModel m;
  m.layout = layout;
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

Json pair_json(const SeenRange& r) { return Json::array({r.lo, r.hi}); }

Json linear_json(const LinearStage& s) {
  Json bias = Json::array(), matrix = Json::array(), quadratic = Json::array();
  for (int i = 0; i < s.axes; ++i) {
    Json b = Json::array(), row = Json::array();
    for (int p = 0; p <= s.bias_degree; ++p) b.push_back(s.bias_dps[i][p]);
    for (int j = 0; j < s.axes; ++j) row.push_back(s.scale_matrix[i][j]);
    bias.push_back(std::move(b));
    matrix.push_back(std::move(row));
    quadratic.push_back(s.quadratic_per_dps[i]);
  }
  Json j;
  j["bias_degree"] = s.bias_degree;
  j["reference_temp_degC"] = s.reference_temp_degC;
  j["bias_dps"] = std::move(bias);
  j["scale_matrix"] = std::move(matrix);
  j["quadratic_per_dps"] = std::move(quadratic);
  // K(T): written only when fitted, so that a stage without it writes what it wrote before.
  bool scale_temperature = false;
  for (int i = 0; i < s.axes; ++i) scale_temperature |= s.scale_temp_per_degC[i] != 0.0;
  if (scale_temperature) {
    Json g = Json::array();
    for (int i = 0; i < s.axes; ++i) g.push_back(s.scale_temp_per_degC[i]);
    j["scale_temp_per_degC"] = std::move(g);
  }
  // H and f0: written only when fitted, likewise.
  if (s.uses_acceleration()) {
    Json h = Json::array();
    for (int i = 0; i < s.axes; ++i) {
      h.push_back(Json::array({s.acc_sensitivity_dps_per_g[i][0], s.acc_sensitivity_dps_per_g[i][1],
                               s.acc_sensitivity_dps_per_g[i][2]}));
    }
    j["acc_sensitivity_dps_per_g"] = std::move(h);
    j["acc_reference_g"] =
        Json::array({s.acc_reference_g[0], s.acc_reference_g[1], s.acc_reference_g[2]});
  }
  return j;
}

Json lead_json(const LeadFilter& f) {
  Json coefficients = Json::array();
  for (int a = 0; a < f.axes; ++a) {
    Json row = Json::array();
    for (int k = 0; k < f.taps; ++k) {
      row.push_back(f.coefficients[static_cast<std::size_t>(a)][static_cast<std::size_t>(k)]);
    }
    coefficients.push_back(std::move(row));
  }
  Json j;
  j["taps"] = f.taps;
  j["coefficients"] = std::move(coefficients);
  bool known = false;
  for (int a = 0; a < f.axes; ++a) known = known || !f.sensor[static_cast<std::size_t>(a)].none();
  if (known) {  // optional: the sensor dynamics the filter was designed against
    Json sensors = Json::array();
    for (int a = 0; a < f.axes; ++a) {
      const SensorDynamics& d = f.sensor[static_cast<std::size_t>(a)];
      Json one;
      one["order"] = d.order;
      one["cutoff_hz"] = d.cutoff_hz;
      one["sample_rate_hz"] = d.sample_rate_hz;
      sensors.push_back(std::move(one));
    }
    j["sensor"] = std::move(sensors);
  }
  return j;
}

Json envelope_json(const TrainedEnvelope& e) {
  Json rates = Json::array();
  for (int i = 0; i < e.axes; ++i) rates.push_back(pair_json(e.rate_range_dps[i]));
  Json j;
  j["rate_range_dps"] = std::move(rates);
  j["temperature"] = e.has_temperature;
  j["temp_range_degC"] = pair_json(e.temp_range_degC);
  j["margin_fraction"] = e.margin_fraction;
  j["min_rate_margin_dps"] = e.min_rate_margin_dps;
  j["min_temp_margin_degC"] = e.min_temp_margin_degC;
  // Optional keys (files before the acceleration inputs have neither).
  if (e.has_temp_rate) {
    j["temp_rate_range_degC_per_min"] = pair_json(e.temp_rate_range_degC_per_min);
    j["min_temp_rate_margin_degC_per_min"] = e.min_temp_rate_margin_degC_per_min;
  }
  if (e.has_acceleration) {
    Json acc = Json::array();
    for (const SeenRange& r : e.acc_range_g) acc.push_back(pair_json(r));
    j["acc_range_g"] = std::move(acc);
    j["min_acc_margin_g"] = e.min_acc_margin_g;
  }
  return j;
}

// An array of `size` finite numbers at `path` (read_vector's rules).
Expected<Eigen::VectorXd> vector_at(const Json& array, const std::string& path, Eigen::Index size) {
  return Reader::read_vector(array, path, size);
}

// A JSON array of `rows` arrays at r.key; returns the array.
Expected<const Json*> rows_field(Reader& r, std::string_view key, std::size_t rows) {
  const Json* a = nullptr;
  GYROGATE_READ(a, r.field(key, Json::value_t::array, "an array of arrays"));
  if (a->size() != rows) {
    return Error{r.at(key), "must have " + std::to_string(rows) + " entries (one per axis), has " +
                                std::to_string(a->size())};
  }
  return a;
}

Expected<LinearStage> read_linear(Reader& r, int axes) {
  LinearStage s = LinearStage::identity(axes);
  std::uint64_t degree = 0;
  GYROGATE_READ(degree, r.unsigned_integer("bias_degree"));
  if (degree > static_cast<std::uint64_t>(LinearStage::kMaxBiasDegree)) {
    return Error{r.at("bias_degree"), "must be in [0, 3], got " + std::to_string(degree)};
  }
  s.bias_degree = static_cast<int>(degree);
  GYROGATE_READ(s.reference_temp_degC, r.number("reference_temp_degC"));
  const auto n = static_cast<std::size_t>(axes);
  const Json* bias = nullptr;
  GYROGATE_READ(bias, rows_field(r, "bias_dps", n));
  const Json* matrix = nullptr;
  GYROGATE_READ(matrix, rows_field(r, "scale_matrix", n));
  Eigen::VectorXd quadratic;
  GYROGATE_READ(quadratic, r.vector("quadratic_per_dps", axes));
  Eigen::VectorXd scale_temperature = Eigen::VectorXd::Zero(axes);  // optional: 0 without it
  if (r.has("scale_temp_per_degC")) {
    GYROGATE_READ(scale_temperature, r.vector("scale_temp_per_degC", axes));
  }
  // H and f0: optional, together (0 without them).
  const Json* acc_sensitivity = nullptr;
  if (r.has("acc_sensitivity_dps_per_g") || r.has("acc_reference_g")) {
    GYROGATE_READ(acc_sensitivity, rows_field(r, "acc_sensitivity_dps_per_g", n));
    Eigen::VectorXd f0;
    GYROGATE_READ(f0, r.vector("acc_reference_g", 3));
    for (int j = 0; j < 3; ++j) s.acc_reference_g[static_cast<std::size_t>(j)] = f0(j);
  }
  for (std::size_t i = 0; i < n; ++i) {
    const std::string row = "[" + std::to_string(i) + "]";
    Eigen::VectorXd b, k;
    GYROGATE_READ(b, vector_at((*bias)[i], r.at("bias_dps") + row, s.bias_degree + 1));
    GYROGATE_READ(k, vector_at((*matrix)[i], r.at("scale_matrix") + row, axes));
    for (int p = 0; p <= s.bias_degree; ++p) s.bias_dps[i][p] = b(p);
    for (int j = 0; j < axes; ++j) s.scale_matrix[i][j] = k(j);
    s.quadratic_per_dps[i] = quadratic(static_cast<Eigen::Index>(i));
    s.scale_temp_per_degC[i] = scale_temperature(static_cast<Eigen::Index>(i));
    if (acc_sensitivity != nullptr) {
      Eigen::VectorXd h;
      GYROGATE_READ(h,
                    vector_at((*acc_sensitivity)[i], r.at("acc_sensitivity_dps_per_g") + row, 3));
      for (int j = 0; j < 3; ++j)
        s.acc_sensitivity_dps_per_g[i][static_cast<std::size_t>(j)] = h(j);
    }
  }
  if (auto st = r.no_unknown_keys(); !st) return st.error();
  if (auto st = s.validate(); !st) return Error{r.at(st.error().where), st.error().what};
  return s;
}

Expected<LeadFilter> read_lead(Reader& r, int axes) {
  LeadFilter f = LeadFilter::identity(axes);
  std::uint64_t taps = 0;
  GYROGATE_READ(taps, r.unsigned_integer("taps"));
  if (taps < 1 || taps > static_cast<std::uint64_t>(LeadFilter::kMaxTaps)) {
    return Error{r.at("taps"), "must be in [1, " + std::to_string(LeadFilter::kMaxTaps) +
                                   "], got " + std::to_string(taps)};
  }
  f.taps = static_cast<int>(taps);
  const Json* rows = nullptr;
  GYROGATE_READ(rows, rows_field(r, "coefficients", static_cast<std::size_t>(axes)));
  for (int a = 0; a < axes; ++a) {
    Eigen::VectorXd c;
    GYROGATE_READ(c, vector_at((*rows)[static_cast<std::size_t>(a)],
                               r.at("coefficients") + "[" + std::to_string(a) + "]", f.taps));
    for (int k = 0; k < f.taps; ++k) {
      f.coefficients[static_cast<std::size_t>(a)][static_cast<std::size_t>(k)] = c(k);
    }
  }
  if (r.has("sensor")) {  // optional: absent in files of before the frequency contracts
    const Json* sensors = nullptr;
    GYROGATE_READ(sensors, rows_field(r, "sensor", static_cast<std::size_t>(axes)));
    for (int a = 0; a < axes; ++a) {
      const std::string at = r.at("sensor") + "[" + std::to_string(a) + "]";
      const Json& one = (*sensors)[static_cast<std::size_t>(a)];
      if (!one.is_object()) return Error{at, "must be an object"};
      Reader sr(one, at);
      SensorDynamics& d = f.sensor[static_cast<std::size_t>(a)];
      std::uint64_t order = 0;
      GYROGATE_READ(order, sr.unsigned_integer("order"));
      d.order = order > 2 ? 3 : static_cast<int>(order);  // 3: out of range, validate() says so
      GYROGATE_READ(d.cutoff_hz, sr.number("cutoff_hz"));
      GYROGATE_READ(d.sample_rate_hz, sr.number("sample_rate_hz"));
      if (auto st = sr.no_unknown_keys(); !st) return st.error();
    }
  }
  if (auto st = r.no_unknown_keys(); !st) return st.error();
  if (auto st = f.validate(); !st) return Error{r.at(st.error().where), st.error().what};
  return f;
}

Expected<SeenRange> read_pair(const Json& a, const std::string& path) {
  Eigen::VectorXd v;
  GYROGATE_READ(v, vector_at(a, path, 2));
  if (v(0) > v(1)) return Error{path, "lo must not exceed hi"};
  return SeenRange{v(0), v(1)};
}

Expected<TrainedEnvelope> read_envelope(Reader& r, int axes) {
  TrainedEnvelope e;
  e.axes = axes;
  const Json* rates = nullptr;
  GYROGATE_READ(rates, rows_field(r, "rate_range_dps", static_cast<std::size_t>(axes)));
  for (int i = 0; i < axes; ++i) {
    GYROGATE_READ(e.rate_range_dps[i],
                  read_pair((*rates)[static_cast<std::size_t>(i)],
                            r.at("rate_range_dps") + "[" + std::to_string(i) + "]"));
  }
  GYROGATE_READ(e.has_temperature, r.boolean("temperature"));
  const Json* temp = nullptr;
  GYROGATE_READ(temp, r.field("temp_range_degC", Json::value_t::array, "[lo, hi]"));
  GYROGATE_READ(e.temp_range_degC, read_pair(*temp, r.at("temp_range_degC")));
  GYROGATE_READ(e.margin_fraction, r.number("margin_fraction"));
  GYROGATE_READ(e.min_rate_margin_dps, r.number("min_rate_margin_dps"));
  GYROGATE_READ(e.min_temp_margin_degC, r.number("min_temp_margin_degC"));
  if (r.has("temp_rate_range_degC_per_min")) {  // optional: with a temperature-rate input
    e.has_temp_rate = true;
    const Json* rate = nullptr;
    GYROGATE_READ(rate, r.field("temp_rate_range_degC_per_min", Json::value_t::array, "[lo, hi]"));
    GYROGATE_READ(e.temp_rate_range_degC_per_min,
                  read_pair(*rate, r.at("temp_rate_range_degC_per_min")));
    GYROGATE_READ(e.min_temp_rate_margin_degC_per_min,
                  r.number("min_temp_rate_margin_degC_per_min"));
  }
  if (r.has("acc_range_g")) {  // optional: with acceleration inputs
    e.has_acceleration = true;
    const Json* acc = nullptr;
    GYROGATE_READ(acc, rows_field(r, "acc_range_g", 3));
    for (std::size_t a = 0; a < 3; ++a) {
      GYROGATE_READ(e.acc_range_g[a],
                    read_pair((*acc)[a], r.at("acc_range_g") + "[" + std::to_string(a) + "]"));
    }
    GYROGATE_READ(e.min_acc_margin_g, r.number("min_acc_margin_g"));
  }
  if (auto st = r.no_unknown_keys(); !st) return st.error();
  if (auto st = e.validate(); !st) return Error{r.at(st.error().where), st.error().what};
  return e;
}

Expected<ResidualInputs> read_residual_inputs(Reader& r, int axes) {
  ResidualInputs in;
  const Json* taps = nullptr;
  GYROGATE_READ(taps, r.field("rate_taps", Json::value_t::array, "an array of tap counts"));
  if (taps->size() != static_cast<std::size_t>(axes)) {
    return Error{r.at("rate_taps"), "must have " + std::to_string(axes) +
                                        " entries (one per axis), has " +
                                        std::to_string(taps->size())};
  }
  in.rate_taps = {0, 0, 0};
  for (std::size_t a = 0; a < taps->size(); ++a) {
    const std::string at = r.at("rate_taps") + "[" + std::to_string(a) + "]";
    if (!(*taps)[a].is_number_unsigned() ||
        (*taps)[a].get<std::uint64_t>() > static_cast<std::uint64_t>(ResidualInputs::kMaxTaps)) {
      return Error{at,
                   "must be an integer in [0, " + std::to_string(ResidualInputs::kMaxTaps) + "]"};
    }
    in.rate_taps[a] = (*taps)[a].get<int>();
  }
  GYROGATE_READ(in.temperature, r.boolean("temperature"));
  if (r.has("temperature_rate")) {  // optional: false in files before it
    GYROGATE_READ(in.temperature_rate, r.boolean("temperature_rate"));
  }
  if (r.has("acceleration")) {  // optional: none in files before it
    const Json* acc = nullptr;
    GYROGATE_READ(acc, r.field("acceleration", Json::value_t::array, "three booleans (x, y, z)"));
    if (acc->size() != 3) {
      return Error{r.at("acceleration"), "must have 3 entries (the accelerometer's x, y, z), has " +
                                             std::to_string(acc->size())};
    }
    for (std::size_t a = 0; a < 3; ++a) {
      if (!(*acc)[a].is_boolean()) {
        return Error{r.at("acceleration") + "[" + std::to_string(a) + "]", "must be a boolean"};
      }
      in.acceleration[a] = (*acc)[a].get<bool>();
    }
  }
  if (auto st = r.no_unknown_keys(); !st) return st.error();
  if (auto st = in.validate(axes); !st) return Error{r.at(st.error().where), st.error().what};
  return in;
}

Expected<GyroModelFile> read_gyro(Reader& r) {
  GyroModelFile file;
  const Json* names = nullptr;
  GYROGATE_READ(names, r.field("axes", Json::value_t::array, "an array of axis names"));
  if (names->empty() || names->size() > static_cast<std::size_t>(GyroModel::kMaxAxes)) {
    return Error{r.at("axes"), "must name 1 to 3 axes, names " + std::to_string(names->size())};
  }
  for (std::size_t i = 0; i < names->size(); ++i) {
    const std::string at = r.at("axes") + "[" + std::to_string(i) + "]";
    if (!(*names)[i].is_string() || (*names)[i].get<std::string>().empty()) {
      return Error{at, "must be a non-empty string"};
    }
    const std::string name = (*names)[i].get<std::string>();
    for (const std::string& seen : file.axis_names) {
      if (seen == name) return Error{at, "axis '" + name + "' appears twice"};
    }
    file.axis_names.push_back(name);
  }
  const int axes = static_cast<int>(file.axis_names.size());
  {
    GYROGATE_OBJECT(linear, r, "linear");
    GYROGATE_READ(file.model.linear, read_linear(linear, axes));
  }
  file.model.lead = LeadFilter::identity(axes);
  if (r.has("lead")) {  // optional: absent in files without a fitted lag (the identity)
    GYROGATE_OBJECT(lead, r, "lead");
    GYROGATE_READ(file.model.lead, read_lead(lead, axes));
  }
  const Json* residuals = nullptr;
  GYROGATE_READ(residuals, r.field("residuals", Json::value_t::array, "an array of residuals"));
  for (std::size_t k = 0; k < residuals->size(); ++k) {
    const std::string path = r.at("residuals") + "[" + std::to_string(k) + "]";
    if (!(*residuals)[k].is_object()) return Error{path, "must be an object"};
    Reader res((*residuals)[k], path);
    std::string axis;
    GYROGATE_READ(axis, res.string("axis"));
    int index = -1;
    for (int i = 0; i < axes; ++i) {
      if (file.axis_names[static_cast<std::size_t>(i)] == axis) index = i;
    }
    if (index < 0) return Error{res.at("axis"), "'" + axis + "' is not one of the gyro's axes"};
    auto& slot = file.model.residual[static_cast<std::size_t>(index)];
    if (slot) return Error{res.at("axis"), "axis '" + axis + "' has a residual already"};
    ResidualElm e;
    {
      GYROGATE_OBJECT(inputs, res, "inputs");
      GYROGATE_READ(e.inputs, read_residual_inputs(inputs, axes));
    }
    GYROGATE_READ(e.elm, read_elm_body(res, e.inputs.flat_layout()));
    if (e.elm.residual) {
      return Error{res.at("residual"), "must be false (the network outputs the correction)"};
    }
    if (auto st = res.no_unknown_keys(); !st) return st.error();
    slot = std::move(e);
  }
  {
    GYROGATE_OBJECT(envelope, r, "envelope");
    GYROGATE_READ(file.model.envelope, read_envelope(envelope, axes));
  }
  if (r.has("temperature_rate")) {  // optional: with a temperature-rate input
    GYROGATE_OBJECT(rate, r, "temperature_rate");
    GYROGATE_READ(file.model.temperature_rate.time_constant_s, rate.number("time_constant_s"));
    GYROGATE_READ(file.model.temperature_rate.sample_rate_hz, rate.number("sample_rate_hz"));
    if (auto st = rate.no_unknown_keys(); !st) return st.error();
    if (auto st = file.model.temperature_rate.validate(); !st) {
      return Error{rate.at(st.error().where), st.error().what};
    }
  }
  GYROGATE_READ(file.trained_only_on_constant_rates, r.boolean("trained_only_on_constant_rates"));
  {
    GYROGATE_OBJECT(training, r, "training");
    GYROGATE_READ(file.training, read_training(training));
  }
  if (auto st = r.no_unknown_keys(); !st) return st.error();
  if (auto st = file.model.validate(); !st) return Error{r.at(st.error().where), st.error().what};
  return file;
}

// The format name and schema version of a document, checked against `expected`.
Status read_header(Reader& r, int expected) {
  std::string format;
  GYROGATE_READ(format, r.string("format"));
  if (format != kModelFormat) {
    return Error{"format", "must be '" + std::string(kModelFormat) + "', got '" + format + "'"};
  }
  std::uint64_t version = 0;
  GYROGATE_READ(version, r.unsigned_integer("schema_version"));
  if (version != static_cast<std::uint64_t>(expected)) {
    return Error{"schema_version", "version " + std::to_string(version) +
                                       " is not supported (this build reads version " +
                                       std::to_string(expected) + ")"};
  }
  return Done{};
}

Expected<Json> parse_json(std::string_view text) {
  Json j;
  try {
    j = Json::parse(text.begin(), text.end());
  } catch (const Json::exception& e) {  // syntax errors, and numbers beyond double's range
    return Error{"(file)", std::string("not valid JSON: ") + e.what()};
  }
  if (!j.is_object()) return Error{"(file)", "must be a JSON object"};
  return j;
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
  GYROGATE_READ(j, parse_json(text));
  Reader r(j, "");
  if (auto s = read_header(r, kModelSchemaVersion); !s) return s.error();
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

std::string to_json(const GyroModelFile& file) {
  const GyroModel& m = file.model;
  Json g;
  g["axes"] = file.axis_names;
  bool sensor_known = false;
  for (const SensorDynamics& d : m.lead.sensor) sensor_known = sensor_known || !d.none();
  if (!m.lead.is_identity() || sensor_known) g["lead"] = lead_json(m.lead);
  g["linear"] = linear_json(m.linear);
  Json residuals = Json::array();
  for (int i = 0; i < m.axes(); ++i) {
    const auto& r = m.residual[static_cast<std::size_t>(i)];
    if (!r) continue;
    Json e;
    e["axis"] = file.axis_names[static_cast<std::size_t>(i)];
    Json taps = Json::array();
    for (int a = 0; a < m.axes(); ++a) taps.push_back(r->inputs.rate_taps[a]);
    e["inputs"] = {{"rate_taps", std::move(taps)}, {"temperature", r->inputs.temperature}};
    if (r->inputs.temperature_rate) e["inputs"]["temperature_rate"] = true;
    if (r->inputs.needs_acceleration()) {
      const auto& acc = r->inputs.acceleration;
      e["inputs"]["acceleration"] = {acc[0], acc[1], acc[2]};
    }
    elm_body_json(e, r->elm);
    residuals.push_back(std::move(e));
  }
  g["residuals"] = std::move(residuals);
  g["envelope"] = envelope_json(m.envelope);
  if (m.needs_temperature_rate()) {
    g["temperature_rate"] = {{"time_constant_s", m.temperature_rate.time_constant_s},
                             {"sample_rate_hz", m.temperature_rate.sample_rate_hz}};
  }
  g["trained_only_on_constant_rates"] = file.trained_only_on_constant_rates;
  g["training"] = training_json(file.training);
  Json j;
  j["format"] = kModelFormat;
  j["schema_version"] = kGyroModelSchemaVersion;
  j["gyro"] = std::move(g);
  return j.dump(2) + "\n";
}

Expected<GyroModelFile> parse_gyro_model_file(std::string_view text) {
  Json j;
  GYROGATE_READ(j, parse_json(text));
  Reader r(j, "");
  if (auto s = read_header(r, kGyroModelSchemaVersion); !s) return s.error();
  GYROGATE_OBJECT(gyro, r, "gyro");
  GyroModelFile file;
  GYROGATE_READ(file, read_gyro(gyro));
  if (auto s = r.no_unknown_keys(); !s) return s.error();
  if (file.axis_names.size() != static_cast<std::size_t>(file.model.axes())) {
    return Error{"gyro.axes", "must name every axis of the model"};
  }
  return file;
}

}  // namespace gyrogate::model
