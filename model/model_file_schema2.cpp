// Schema 2 of the model file (model/model_file.hpp): one model per gyro.
#include <string>

#include "base/axes.hpp"
#include "model/json_reader.hpp"
#include "model/model_file.hpp"
#include "model/model_file_common.hpp"

namespace gyrogate::model {

namespace {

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
      const auto& row = s.acc_sensitivity_dps_per_g[static_cast<std::size_t>(i)];
      h.push_back(Json::array({row[0], row[1], row[2]}));
    }
    j["acc_sensitivity_dps_per_g"] = std::move(h);
    const auto& f0 = s.acc_reference_g;
    j["acc_reference_g"] = Json::array({f0[0], f0[1], f0[2]});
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

// "name[i]": the path of entry i of the array at `name`.
std::string entry(const std::string& name, std::size_t i) {
  return name + "[" + std::to_string(i) + "]";
}

Expected<LinearStage> read_linear(JsonReader& r, int axes) {
  LinearStage s = LinearStage::identity(axes);
  std::uint64_t degree = 0;
  if (!r.unsigned_integer("bias_degree", degree)) return r.error();
  if (degree > static_cast<std::uint64_t>(LinearStage::kMaxBiasDegree)) {
    return Error{r.at("bias_degree"), "must be in [0, 3], got " + std::to_string(degree)};
  }
  s.bias_degree = static_cast<int>(degree);
  r.number("reference_temp_degC", s.reference_temp_degC);
  const auto n = static_cast<std::size_t>(axes);
  const Json* bias = nullptr;
  r.rows("bias_dps", n, bias);
  const Json* matrix = nullptr;
  r.rows("scale_matrix", n, matrix);
  Eigen::VectorXd quadratic;
  r.vector("quadratic_per_dps", axes, quadratic);
  Eigen::VectorXd scale_temperature = Eigen::VectorXd::Zero(axes);  // optional: 0 without it
  if (r.has("scale_temp_per_degC")) r.vector("scale_temp_per_degC", axes, scale_temperature);
  // H and f0: optional, together (0 without them).
  const Json* acc_sensitivity = nullptr;
  Eigen::VectorXd acc_reference = Eigen::VectorXd::Zero(3);
  if (r.has("acc_sensitivity_dps_per_g") || r.has("acc_reference_g")) {
    r.rows("acc_sensitivity_dps_per_g", n, acc_sensitivity);
    r.vector("acc_reference_g", 3, acc_reference);
  }
  if (!r.ok()) return r.error();
  for (std::size_t i = 0; i < n; ++i) {
    Eigen::VectorXd b, k;
    if (!r.take(read_number_array((*bias)[i], entry(r.at("bias_dps"), i), s.bias_degree + 1), b) ||
        !r.take(read_number_array((*matrix)[i], entry(r.at("scale_matrix"), i), axes), k)) {
      return r.error();
    }
    for (int p = 0; p <= s.bias_degree; ++p) s.bias_dps[i][p] = b(p);
    for (int j = 0; j < axes; ++j) s.scale_matrix[i][j] = k(j);
    s.quadratic_per_dps[i] = quadratic(static_cast<Eigen::Index>(i));
    s.scale_temp_per_degC[i] = scale_temperature(static_cast<Eigen::Index>(i));
    if (acc_sensitivity != nullptr) {
      Eigen::VectorXd h;
      if (!r.take(read_number_array((*acc_sensitivity)[i],
                                    entry(r.at("acc_sensitivity_dps_per_g"), i), 3),
                  h)) {
        return r.error();
      }
      for (std::size_t j = 0; j < 3; ++j) {
        s.acc_sensitivity_dps_per_g[i][j] = h(static_cast<Eigen::Index>(j));
      }
    }
  }
  for (std::size_t j = 0; j < 3; ++j) {
    s.acc_reference_g[j] = acc_reference(static_cast<Eigen::Index>(j));
  }
  if (auto st = r.finish(); !st) return st.error();
  if (auto st = s.validate(); !st) return Error{r.at(st.error().where), st.error().what};
  return s;
}

Expected<LeadFilter> read_lead(JsonReader& r, int axes) {
  LeadFilter f = LeadFilter::identity(axes);
  std::uint64_t taps = 0;
  if (!r.unsigned_integer("taps", taps)) return r.error();
  if (taps < 1 || taps > static_cast<std::uint64_t>(LeadFilter::kMaxTaps)) {
    return Error{r.at("taps"), "must be in [1, " + std::to_string(LeadFilter::kMaxTaps) +
                                   "], got " + std::to_string(taps)};
  }
  f.taps = static_cast<int>(taps);
  const auto n = static_cast<std::size_t>(axes);
  const Json* rows = nullptr;
  if (!r.rows("coefficients", n, rows)) return r.error();
  for (std::size_t a = 0; a < n; ++a) {
    Eigen::VectorXd c;
    if (!r.take(read_number_array((*rows)[a], entry(r.at("coefficients"), a), f.taps), c)) {
      return r.error();
    }
    for (int k = 0; k < f.taps; ++k) f.coefficients[a][static_cast<std::size_t>(k)] = c(k);
  }
  if (r.has("sensor")) {  // optional: absent in files of before the frequency contracts
    const Json* sensors = nullptr;
    if (!r.rows("sensor", n, sensors)) return r.error();
    for (std::size_t a = 0; a < n; ++a) {
      const std::string at = entry(r.at("sensor"), a);
      const Json& one = (*sensors)[a];
      if (!one.is_object()) return Error{at, "must be an object"};
      JsonReader sr(one, at);
      SensorDynamics& d = f.sensor[a];
      std::uint64_t order = 0;
      if (!sr.unsigned_integer("order", order)) return sr.error();
      d.order = order > 2 ? 3 : static_cast<int>(order);  // 3: out of range, validate() says so
      sr.number("cutoff_hz", d.cutoff_hz);
      sr.number("sample_rate_hz", d.sample_rate_hz);
      if (auto st = sr.finish(); !st) return st.error();
    }
  }
  if (auto st = r.finish(); !st) return st.error();
  if (auto st = f.validate(); !st) return Error{r.at(st.error().where), st.error().what};
  return f;
}

Expected<SeenRange> read_pair(const Json& a, const std::string& path) {
  Expected<Eigen::VectorXd> v = read_number_array(a, path, 2);
  if (!v) return v.error();
  if (v.value()(0) > v.value()(1)) return Error{path, "lo must not exceed hi"};
  return SeenRange{v.value()(0), v.value()(1)};
}

// The [lo, hi] at `key` of r.
bool read_pair(JsonReader& r, std::string_view key, SeenRange& out) {
  const Json* pair = nullptr;
  return r.field(key, Json::value_t::array, "[lo, hi]", pair) &&
         r.take(read_pair(*pair, r.at(key)), out);
}

Expected<TrainedEnvelope> read_envelope(JsonReader& r, int axes) {
  TrainedEnvelope e;
  e.axes = axes;
  const Json* rates = nullptr;
  if (!r.rows("rate_range_dps", static_cast<std::size_t>(axes), rates)) return r.error();
  for (int i = 0; i < axes; ++i) {
    const auto ii = static_cast<std::size_t>(i);
    if (!r.take(read_pair((*rates)[ii], entry(r.at("rate_range_dps"), ii)), e.rate_range_dps[i])) {
      return r.error();
    }
  }
  r.boolean("temperature", e.has_temperature);
  read_pair(r, "temp_range_degC", e.temp_range_degC);
  r.number("margin_fraction", e.margin_fraction);
  r.number("min_rate_margin_dps", e.min_rate_margin_dps);
  r.number("min_temp_margin_degC", e.min_temp_margin_degC);
  if (r.has("temp_rate_range_degC_per_min")) {  // optional: with a temperature-rate input
    e.has_temp_rate = true;
    read_pair(r, "temp_rate_range_degC_per_min", e.temp_rate_range_degC_per_min);
    r.number("min_temp_rate_margin_degC_per_min", e.min_temp_rate_margin_degC_per_min);
  }
  if (r.has("acc_range_g")) {  // optional: with acceleration inputs
    e.has_acceleration = true;
    const Json* acc = nullptr;
    if (!r.rows("acc_range_g", e.acc_range_g.size(), acc)) return r.error();
    for (std::size_t a = 0; a < e.acc_range_g.size(); ++a) {
      if (!r.take(read_pair((*acc)[a], entry(r.at("acc_range_g"), a)), e.acc_range_g[a])) {
        return r.error();
      }
    }
    r.number("min_acc_margin_g", e.min_acc_margin_g);
  }
  if (auto st = r.finish(); !st) return st.error();
  if (auto st = e.validate(); !st) return Error{r.at(st.error().where), st.error().what};
  return e;
}

Expected<ResidualInputs> read_residual_inputs(JsonReader& r, int axes) {
  ResidualInputs in;
  const Json* taps = nullptr;
  if (!r.field("rate_taps", Json::value_t::array, "an array of tap counts", taps)) {
    return r.error();
  }
  if (taps->size() != static_cast<std::size_t>(axes)) {
    return Error{r.at("rate_taps"), "must have " + std::to_string(axes) +
                                        " entries (one per axis), has " +
                                        std::to_string(taps->size())};
  }
  in.rate_taps = {0, 0, 0};
  for (std::size_t a = 0; a < taps->size(); ++a) {
    if (!(*taps)[a].is_number_unsigned() ||
        (*taps)[a].get<std::uint64_t>() > static_cast<std::uint64_t>(ResidualInputs::kMaxTaps)) {
      return Error{entry(r.at("rate_taps"), a),
                   "must be an integer in [0, " + std::to_string(ResidualInputs::kMaxTaps) + "]"};
    }
    in.rate_taps[a] = (*taps)[a].get<int>();
  }
  r.boolean("temperature", in.temperature);
  if (r.has("temperature_rate")) {  // optional: false in files before it
    r.boolean("temperature_rate", in.temperature_rate);
  }
  if (r.has("acceleration")) {  // optional: none in files before it
    const Json* acc = nullptr;
    if (!r.field("acceleration", Json::value_t::array, "three booleans (x, y, z)", acc)) {
      return r.error();
    }
    if (acc->size() != in.acceleration.size()) {
      return Error{r.at("acceleration"), "must have 3 entries (the accelerometer's x, y, z), has " +
                                             std::to_string(acc->size())};
    }
    for (std::size_t a = 0; a < in.acceleration.size(); ++a) {
      if (!(*acc)[a].is_boolean())
        return Error{entry(r.at("acceleration"), a), "must be a boolean"};
      in.acceleration[a] = (*acc)[a].get<bool>();
    }
  }
  if (auto st = r.finish(); !st) return st.error();
  if (auto st = in.validate(axes); !st) return Error{r.at(st.error().where), st.error().what};
  return in;
}

// Entry k of "residuals": its network goes to its axis' slot of file.model.
Status read_residual(const Json& j, const std::string& path, GyroModelFile& file) {
  if (!j.is_object()) return Error{path, "must be an object"};
  JsonReader r(j, path);
  std::string axis;
  if (!r.string("axis", axis)) return r.error();
  const int axes = static_cast<int>(file.axis_names.size());
  int index = -1;
  for (int i = 0; i < axes; ++i) {
    if (file.axis_names[static_cast<std::size_t>(i)] == axis) index = i;
  }
  if (index < 0) return Error{r.at("axis"), "'" + axis + "' is not one of the gyro's axes"};
  auto& slot = file.model.residual[static_cast<std::size_t>(index)];
  if (slot) return Error{r.at("axis"), "axis '" + axis + "' has a residual already"};
  ResidualElm e;
  std::optional<JsonReader> inputs = r.object("inputs");
  if (!inputs) return r.error();
  if (!r.take(read_residual_inputs(*inputs, axes), e.inputs) ||
      !r.take(read_elm_body(r, e.inputs.flat_layout()), e.elm)) {
    return r.error();
  }
  if (e.elm.residual) {
    return Error{r.at("residual"), "must be false (the network outputs the correction)"};
  }
  if (auto st = r.finish(); !st) return st.error();
  slot = std::move(e);
  return Done{};
}

Expected<GyroModelFile> read_gyro(JsonReader& r) {
  GyroModelFile file;
  const Json* names = nullptr;
  if (!r.field("axes", Json::value_t::array, "an array of axis names", names)) return r.error();
  if (names->empty() || names->size() > gyrogate::kMaxAxes) {
    return Error{r.at("axes"), "must name 1 to " + std::to_string(gyrogate::kMaxAxes) +
                                   " axes, names " + std::to_string(names->size())};
  }
  for (std::size_t i = 0; i < names->size(); ++i) {
    const std::string at = entry(r.at("axes"), i);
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
  std::optional<JsonReader> linear = r.object("linear");
  if (!linear || !r.take(read_linear(*linear, axes), file.model.linear)) return r.error();
  file.model.lead = LeadFilter::identity(axes);
  if (r.has("lead")) {  // optional: absent in files without a fitted lag (the identity)
    std::optional<JsonReader> lead = r.object("lead");
    if (!lead || !r.take(read_lead(*lead, axes), file.model.lead)) return r.error();
  }
  const Json* residuals = nullptr;
  if (!r.field("residuals", Json::value_t::array, "an array of residuals", residuals)) {
    return r.error();
  }
  for (std::size_t k = 0; k < residuals->size(); ++k) {
    if (auto st = read_residual((*residuals)[k], entry(r.at("residuals"), k), file); !st) {
      return st.error();
    }
  }
  std::optional<JsonReader> envelope = r.object("envelope");
  if (!envelope || !r.take(read_envelope(*envelope, axes), file.model.envelope)) return r.error();
  if (r.has("temperature_rate")) {  // optional: with a temperature-rate input
    std::optional<JsonReader> rate = r.object("temperature_rate");
    if (!rate) return r.error();
    rate->number("time_constant_s", file.model.temperature_rate.time_constant_s);
    rate->number("sample_rate_hz", file.model.temperature_rate.sample_rate_hz);
    if (auto st = rate->finish(); !st) return st.error();
    if (auto st = file.model.temperature_rate.validate(); !st) {
      return Error{rate->at(st.error().where), st.error().what};
    }
  }
  if (!r.boolean("trained_only_on_constant_rates", file.trained_only_on_constant_rates)) {
    return r.error();
  }
  std::optional<JsonReader> training = r.object("training");
  if (!training || !r.take(read_training(*training), file.training)) return r.error();
  if (auto st = r.finish(); !st) return st.error();
  if (auto st = file.model.validate(); !st) return Error{r.at(st.error().where), st.error().what};
  return file;
}

}  // namespace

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
  return document_text(j);
}

Expected<GyroModelFile> parse_gyro_model_file(std::string_view text) {
  Expected<Json> document = parse_json_object(text);
  if (!document) return document.error();
  JsonReader r(document.value(), "");
  if (auto s = read_header(r, kGyroModelSchemaVersion); !s) return s.error();
  std::optional<JsonReader> gyro = r.object("gyro");
  if (!gyro) return r.error();
  Expected<GyroModelFile> file = read_gyro(*gyro);
  if (!file) return file.error();
  if (auto s = r.finish(); !s) return s.error();
  if (file.value().axis_names.size() != static_cast<std::size_t>(file.value().model.axes())) {
    return Error{"gyro.axes", "must name every axis of the model"};
  }
  return file;
}

}  // namespace gyrogate::model
