#include "calib/sim/profile_toml.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <initializer_list>
#include <optional>
#include <utility>
#include <vector>

#include "base/number_text.hpp"
#include "calib/io/toml_document.hpp"

namespace gyrogate::calib {
namespace {

enum class Rule { kAny, kPositive, kNonNegative };

// The keys of one table: only() refuses any key outside a list (before any value is read, so a
// misspelt key is named as such, not as the missing one it should have been).
class Fields {
 public:
  Fields(const toml::table& table, std::string_view source, std::string path)
      : table_(table), source_(source), path_(std::move(path)) {}

  [[nodiscard]] Error error_at(const toml::node& node, const std::string& key,
                               std::string what) const {
    return Error{toml_place(node, source_) + ": " + path_ + "." + key, std::move(what)};
  }

  // The node of `key`, nullptr when absent.
  const toml::node* node(const std::string& key) { return table_.get(key); }

  // A required number (or, with a fallback, an optional one) obeying `rule`.
  Expected<double> number(const std::string& key, Rule rule,
                          std::optional<double> fallback = std::nullopt) {
    const toml::node* n = node(key);
    if (n == nullptr) {
      if (fallback) return *fallback;
      return Error{toml_place(table_, source_) + ": " + path_ + "." + key, "is missing"};
    }
    const std::optional<double> v = n->value<double>();
    if (!v || !std::isfinite(*v)) return error_at(*n, key, "must be a finite number");
    if (rule == Rule::kPositive && !(*v > 0.0)) {
      return error_at(*n, key, "must be > 0, got " + shortest_number_text(*v));
    }
    if (rule == Rule::kNonNegative && *v < 0.0) {
      return error_at(*n, key, "must be >= 0, got " + shortest_number_text(*v));
    }
    return *v;
  }

  // A required non-empty array.
  Expected<const toml::array*> array(const std::string& key) {
    const toml::node* n = node(key);
    if (n == nullptr) {
      return Error{toml_place(table_, source_) + ": " + path_ + "." + key, "is missing"};
    }
    const toml::array* a = n->as_array();
    if (a == nullptr || a->empty()) return error_at(*n, key, "must be a non-empty array");
    return a;
  }

  [[nodiscard]] Status only(const std::vector<std::string>& known) const {
    for (const auto& [key, value] : table_) {
      const std::string k(key.str());
      if (std::find(known.begin(), known.end(), k) == known.end()) {
        std::string list;
        for (const std::string& name : known) list += (list.empty() ? "" : ", ") + name;
        return error_at(value, k, "unknown key (known here: " + list + ")");
      }
    }
    return Done{};
  }

 private:
  const toml::table& table_;
  std::string_view source_;
  std::string path_;
};

// Reads the numbers `keys` (with their rules and optional defaults) into `out`, in order.
struct Key {
  const char* name;
  Rule rule;
  std::optional<double> fallback;
};
// The table's keys are `kind` (a profile's or temperature's table; not a step's) and `keys`.
Status read_numbers(Fields& fields, std::initializer_list<Key> keys, std::vector<double>* out,
                    bool with_kind = true) {
  std::vector<std::string> known;
  if (with_kind) known.push_back("kind");
  for (const Key& key : keys) known.push_back(key.name);
  if (Status s = fields.only(known); !s.ok()) return s;
  for (const Key& key : keys) {
    Expected<double> v = fields.number(key.name, key.rule, key.fallback);
    if (!v.ok()) return v.error();
    out->push_back(v.value());
  }
  return Done{};
}

Expected<std::string> kind_of(const toml::table& table, Fields& fields, std::string_view source,
                              const std::string& path, std::string_view kinds) {
  const toml::node* kind = fields.node("kind");
  if (kind == nullptr) {
    return Error{toml_place(table, source) + ": " + path + ".kind",
                 "is missing (one of " + std::string(kinds) + ")"};
  }
  const std::optional<std::string> text = kind->value<std::string>();
  if (!text)
    return fields.error_at(*kind, "kind", "must be a string: one of " + std::string(kinds));
  return *text;
}

constexpr std::string_view kRateKinds = "constant, steps, sine, chirp, ramp, sum, sequence";

Expected<RateProfile> rate_profile(const toml::node& node, std::string_view source,
                                   const std::string& path) {
  if (const std::optional<double> v = node.value<double>()) {
    if (!std::isfinite(*v)) {
      return Error{toml_place(node, source) + ": " + path, "must be a finite number"};
    }
    return RateProfile::constant(*v);
  }
  const toml::table* table = node.as_table();
  if (table == nullptr) {
    return Error{toml_place(node, source) + ": " + path,
                 "must be a number (a constant rate in deg/s) or a table with kind = one of " +
                     std::string(kRateKinds)};
  }
  Fields fields(*table, source, path);
  Expected<std::string> kind = kind_of(*table, fields, source, path, kRateKinds);
  if (!kind.ok()) return kind.error();
  std::vector<double> v;
  const std::string& k = kind.value();
  if (k == "constant") {
    if (Status s = read_numbers(fields, {{"rate_dps", Rule::kAny, {}}}, &v); !s.ok()) {
      return s.error();
    }
    return RateProfile::constant(v[0]);
  }
  if (k == "sine") {
    if (Status s = read_numbers(fields,
                                {{"amplitude_dps", Rule::kAny, {}},
                                 {"frequency_hz", Rule::kNonNegative, {}},
                                 {"offset_dps", Rule::kAny, 0.0},
                                 {"phase_rad", Rule::kAny, 0.0}},
                                &v);
        !s.ok()) {
      return s.error();
    }
    return RateProfile::sine(v[0], v[1], v[2], v[3]);
  }
  if (k == "chirp") {
    if (Status s = read_numbers(fields,
                                {{"amplitude_dps", Rule::kAny, {}},
                                 {"start_frequency_hz", Rule::kNonNegative, {}},
                                 {"end_frequency_hz", Rule::kNonNegative, {}},
                                 {"duration_s", Rule::kPositive, {}},
                                 {"offset_dps", Rule::kAny, 0.0}},
                                &v);
        !s.ok()) {
      return s.error();
    }
    return RateProfile::chirp(v[0], v[1], v[2], v[3], v[4]);
  }
  if (k == "ramp") {
    if (Status s = read_numbers(fields,
                                {{"start_dps", Rule::kAny, {}},
                                 {"end_dps", Rule::kAny, {}},
                                 {"duration_s", Rule::kPositive, {}}},
                                &v);
        !s.ok()) {
      return s.error();
    }
    return RateProfile::ramp(v[0], v[1], v[2]);
  }
  if (k == "steps") {
    if (Status s = fields.only({"kind", "steps"}); !s.ok()) return s.error();
    Expected<const toml::array*> steps = fields.array("steps");
    if (!steps.ok()) return steps.error();
    std::vector<RateStep> out;
    for (std::size_t i = 0; i < steps.value()->size(); ++i) {
      const toml::node& item = *steps.value()->get(i);
      const std::string item_path = path + ".steps[" + std::to_string(i) + "]";
      const toml::table* step = item.as_table();
      if (step == nullptr) {
        return Error{toml_place(item, source) + ": " + item_path,
                     "must be a table { duration_s = ..., rate_dps = ... }"};
      }
      Fields step_fields(*step, source, item_path);
      std::vector<double> w;
      if (Status s = read_numbers(
              step_fields, {{"duration_s", Rule::kPositive, {}}, {"rate_dps", Rule::kAny, {}}}, &w,
              false);
          !s.ok()) {
        return s.error();
      }
      out.push_back({w[0], w[1]});
    }
    return RateProfile::steps(std::move(out));
  }
  if (k == "sum") {
    if (Status s = fields.only({"kind", "parts"}); !s.ok()) return s.error();
    Expected<const toml::array*> parts = fields.array("parts");
    if (!parts.ok()) return parts.error();
    std::vector<RateProfile> out;
    for (std::size_t i = 0; i < parts.value()->size(); ++i) {
      Expected<RateProfile> part =
          rate_profile(*parts.value()->get(i), source, path + ".parts[" + std::to_string(i) + "]");
      if (!part.ok()) return part.error();
      out.push_back(std::move(part).value());
    }
    return RateProfile::sum(std::move(out));
  }
  if (k == "sequence") {
    if (Status s = fields.only({"kind", "segments"}); !s.ok()) return s.error();
    Expected<const toml::array*> segments = fields.array("segments");
    if (!segments.ok()) return segments.error();
    std::vector<ProfileSegment> out;
    for (std::size_t i = 0; i < segments.value()->size(); ++i) {
      const toml::node& item = *segments.value()->get(i);
      const std::string item_path = path + ".segments[" + std::to_string(i) + "]";
      const toml::table* segment = item.as_table();
      if (segment == nullptr) {
        return Error{toml_place(item, source) + ": " + item_path,
                     "must be a table { duration_s = ..., profile = ... }"};
      }
      Fields segment_fields(*segment, source, item_path);
      if (Status s = segment_fields.only({"duration_s", "profile"}); !s.ok()) return s.error();
      Expected<double> duration = segment_fields.number("duration_s", Rule::kPositive);
      if (!duration.ok()) return duration.error();
      const toml::node* profile = segment_fields.node("profile");
      if (profile == nullptr) {
        return Error{toml_place(item, source) + ": " + item_path + ".profile", "is missing"};
      }
      Expected<RateProfile> inner = rate_profile(*profile, source, item_path + ".profile");
      if (!inner.ok()) return inner.error();
      out.push_back({duration.value(), std::move(inner).value()});
    }
    return RateProfile::sequence(std::move(out));
  }
  return fields.error_at(
      *table->get("kind"), "kind",
      "unknown profile kind '" + k + "' (known: " + std::string(kRateKinds) + ")");
}

template <typename T, typename Parse>
Expected<T> parse_value_text(std::string_view text, std::string_view option, Parse parse) {
  const std::string key = std::string(option.substr(option.find_first_not_of('-')));
  // A quoted key: option names such as "profile-x" are bare keys, but stay safe for any name.
  const std::string document = "\"" + key + "\" = " + std::string(text);
  const std::size_t prefix = document.size() - text.size();
  // "OPTION:1:COLUMN..." (a column of the document) -> "OPTION:COLUMN..." (a column of TEXT).
  const auto relocated = [&](Error error) {
    const std::string head = std::string(option) + ":1:";
    if (error.where.rfind(head, 0) == 0) {
      std::size_t end = head.size();
      while (end < error.where.size() &&
             std::isdigit(static_cast<unsigned char>(error.where[end]))) {
        ++end;
      }
      const std::size_t column = std::stoul(error.where.substr(head.size(), end - head.size()));
      error.where = std::string(option) + ":" +
                    std::to_string(column > prefix ? column - prefix : 1) + error.where.substr(end);
    }
    return error;
  };
  Expected<toml::table> parsed = parse_toml_document(document, option);
  if (!parsed.ok()) return relocated(parsed.error());
  const toml::node* node = parsed.value().get(key);
  if (node == nullptr || parsed.value().size() != 1) {
    return Error{std::string(option), "must be one TOML value, got '" + std::string(text) + "'"};
  }
  Expected<T> value = parse(*node, option, std::string(option));
  if (!value.ok()) return relocated(value.error());
  return value;
}

}  // namespace

Expected<RateProfile> rate_profile_from_toml(const toml::node& node, std::string_view source,
                                             const std::string& key_path) {
  Expected<RateProfile> profile = rate_profile(node, source, key_path);
  if (!profile.ok()) return profile;
  // Every rule is checked above with its place; this is the profile's own check, kept so that
  // no profile that validate() refuses can leave here.
  if (Status s = profile.value().validate(); !s.ok()) {
    return Error{toml_place(node, source) + ": " + key_path + "." + s.error().where,
                 s.error().what};
  }
  return profile;
}

Expected<TemperatureProfile> temperature_from_toml(const toml::node& node, std::string_view source,
                                                   const std::string& key_path) {
  constexpr std::string_view kKinds = "constant, self_heating, ramp";
  if (const std::optional<double> v = node.value<double>()) {
    if (!std::isfinite(*v)) {
      return Error{toml_place(node, source) + ": " + key_path, "must be a finite number"};
    }
    return TemperatureProfile::constant(*v);
  }
  const toml::table* table = node.as_table();
  if (table == nullptr) {
    return Error{toml_place(node, source) + ": " + key_path,
                 "must be a number (degC) or a table with kind = one of " + std::string(kKinds)};
  }
  Fields fields(*table, source, key_path);
  Expected<std::string> kind = kind_of(*table, fields, source, key_path, kKinds);
  if (!kind.ok()) return kind.error();
  std::vector<double> v;
  if (kind.value() == "constant") {
    if (Status s = read_numbers(fields, {{"degC", Rule::kAny, {}}}, &v); !s.ok()) {
      return s.error();
    }
    return TemperatureProfile::constant(v[0]);
  }
  if (kind.value() == "self_heating") {
    if (Status s = read_numbers(fields,
                                {{"start_degC", Rule::kAny, {}},
                                 {"rise_degC", Rule::kAny, {}},
                                 {"time_constant_s", Rule::kPositive, {}}},
                                &v);
        !s.ok()) {
      return s.error();
    }
    return TemperatureProfile::self_heating(v[0], v[1], v[2]);
  }
  if (kind.value() == "ramp") {
    if (Status s = read_numbers(fields,
                                {{"from_degC", Rule::kAny, {}},
                                 {"to_degC", Rule::kAny, {}},
                                 {"degC_per_min", Rule::kPositive, {}}},
                                &v);
        !s.ok()) {
      return s.error();
    }
    return TemperatureProfile::chamber_ramp(v[0], v[1], v[2]);
  }
  return fields.error_at(
      *table->get("kind"), "kind",
      "unknown temperature kind '" + kind.value() + "' (known: " + std::string(kKinds) + ")");
}

namespace {

// A direction: "x", "-y", ... or an array of three finite numbers, not all 0.
Expected<Vector3> direction(const toml::node& node, std::string_view source,
                            const std::string& path) {
  if (const std::optional<std::string> name = node.value<std::string>()) {
    const std::string& n = *name;
    const bool negative = !n.empty() && n[0] == '-';
    const std::string axis = negative || (!n.empty() && n[0] == '+') ? n.substr(1) : n;
    const double sign = negative ? -1.0 : 1.0;
    if (axis == "x") return Vector3{sign, 0.0, 0.0};
    if (axis == "y") return Vector3{0.0, sign, 0.0};
    if (axis == "z") return Vector3{0.0, 0.0, sign};
    return Error{toml_place(node, source) + ": " + path,
                 "must be x, y, z, -x, -y, -z or an array of three numbers, got '" + n + "'"};
  }
  Expected<Vector3> v = vector3_from_toml(node, source, path);
  if (!v.ok()) return v;
  const Vector3& d = v.value();
  if (d[0] == 0.0 && d[1] == 0.0 && d[2] == 0.0) {
    return Error{toml_place(node, source) + ": " + path, "must not be all 0"};
  }
  return v;
}

}  // namespace

Expected<Vector3> vector3_from_toml(const toml::node& node, std::string_view source,
                                    const std::string& key_path) {
  const toml::array* a = node.as_array();
  if (a == nullptr || a->size() != 3) {
    return Error{toml_place(node, source) + ": " + key_path,
                 "must be an array of three numbers (x, y, z)"};
  }
  Vector3 out{};
  for (std::size_t i = 0; i < 3; ++i) {
    const std::optional<double> v = a->get(i)->value<double>();
    if (!v || !std::isfinite(*v)) {
      return Error{toml_place(*a->get(i), source) + ": " + key_path + "[" + std::to_string(i) + "]",
                   "must be a finite number"};
    }
    out[i] = *v;
  }
  return out;
}

Expected<TableTilt> tilt_from_toml(const toml::node& node, std::string_view source,
                                   const std::string& key_path) {
  const toml::table* table = node.as_table();
  if (table == nullptr) {
    return Error{toml_place(node, source) + ": " + key_path,
                 "must be a table { axis = \"x\" or [x, y, z], angle_deg = ... }"};
  }
  Fields fields(*table, source, key_path);
  if (Status s = fields.only({"axis", "angle_deg"}); !s.ok()) return s.error();
  TableTilt tilt;
  const toml::node* axis = fields.node("axis");
  if (axis == nullptr)
    return Error{toml_place(*table, source) + ": " + key_path + ".axis", "is missing"};
  Expected<Vector3> d = direction(*axis, source, key_path + ".axis");
  if (!d.ok()) return d.error();
  tilt.axis = d.value();
  Expected<double> angle = fields.number("angle_deg", Rule::kAny);
  if (!angle.ok()) return angle.error();
  tilt.angle_deg = angle.value();
  return tilt;
}

Expected<LinearVibration> vibration_from_toml(const toml::node& node, std::string_view source,
                                              const std::string& key_path) {
  const toml::table* table = node.as_table();
  if (table == nullptr) {
    return Error{toml_place(node, source) + ": " + key_path,
                 "must be a table { amplitude_g = ..., frequency_hz = ..., direction = ... }"};
  }
  Fields fields(*table, source, key_path);
  if (Status s = fields.only({"amplitude_g", "frequency_hz", "direction", "phase_rad"}); !s.ok()) {
    return s.error();
  }
  LinearVibration vibration;
  Expected<double> amplitude = fields.number("amplitude_g", Rule::kNonNegative);
  if (!amplitude.ok()) return amplitude.error();
  Expected<double> frequency = fields.number("frequency_hz", Rule::kNonNegative);
  if (!frequency.ok()) return frequency.error();
  Expected<double> phase = fields.number("phase_rad", Rule::kAny, 0.0);
  if (!phase.ok()) return phase.error();
  vibration.amplitude_g = amplitude.value();
  vibration.frequency_hz = frequency.value();
  vibration.phase_rad = phase.value();
  if (const toml::node* d = fields.node("direction")) {
    Expected<Vector3> e = direction(*d, source, key_path + ".direction");
    if (!e.ok()) return e.error();
    vibration.direction = e.value();
  }
  return vibration;
}

Expected<RateProfile> parse_rate_profile_text(std::string_view text, std::string_view option) {
  return parse_value_text<RateProfile>(text, option, rate_profile_from_toml);
}

Expected<TemperatureProfile> parse_temperature_text(std::string_view text,
                                                    std::string_view option) {
  return parse_value_text<TemperatureProfile>(text, option, temperature_from_toml);
}

}  // namespace gyrogate::calib
