#include "calib/sim/simulation_plan.hpp"

#include <cmath>
#include <string>

#include "base/number_text.hpp"
#include "calib/io/toml_document.hpp"
#include "calib/sim/profile_toml.hpp"

namespace gyrogate::calib {

Expected<SimulationPlan> parse_simulation_plan(std::string_view text, std::string_view source,
                                               double default_temp_degC) {
  Expected<toml::table> parsed = parse_toml_document(text, source);
  if (!parsed.ok()) return parsed.error();
  const toml::table& root = parsed.value();
  const std::string file(source);
  for (const auto& [key, node] : root) {
    if (key != "segment") {
      return Error{toml_place(node, source) + ": " + std::string(key.str()),
                   "unknown key (known: segment, as [[segment]] tables)"};
    }
  }
  const toml::array* segments = root["segment"].as_array();
  if (segments == nullptr || segments->empty() || !segments->is_array_of_tables()) {
    return Error{file,
                 "has no [[segment]] tables (each with duration_s and x, y, z, "
                 "temperature_degC or temperature)"};
  }
  SimulationPlan plan;
  for (std::size_t i = 0; i < segments->size(); ++i) {
    const toml::table& t = *segments->get(i)->as_table();
    const std::string where = "segment[" + std::to_string(i + 1) + "]";
    const std::string place = toml_place(t, source);
    SimulationSegment segment;
    segment.temperature = TemperatureProfile::constant(default_temp_degC);
    bool has_duration = false;
    bool has_temperature = false;
    for (const auto& [key, node] : t) {
      const std::string k(key.str());
      const std::string key_where = toml_place(node, source) + ": " + where + "." + k;
      if (k == "duration_s") {
        const auto v = node.value<double>();
        if (!v || !std::isfinite(*v) || *v <= 0.0) {
          return Error{key_where, "must be a number > 0 (seconds)"};
        }
        segment.duration_s = *v;
        has_duration = true;
      } else if (k == "x" || k == "y" || k == "z") {
        Expected<RateProfile> profile = rate_profile_from_toml(node, source, where + "." + k);
        if (!profile.ok()) return profile.error();
        (k == "x"   ? segment.rates.x
         : k == "y" ? segment.rates.y
                    : segment.rates.z) = std::move(profile).value();
      } else if (k == "temperature_degC" || k == "temperature") {
        if (has_temperature) {
          return Error{key_where, "a segment gives temperature_degC or temperature, not both"};
        }
        if (k == "temperature_degC" && !node.is_number()) {
          return Error{key_where, "must be a number (degC); a profile goes to `temperature`"};
        }
        Expected<TemperatureProfile> temperature =
            temperature_from_toml(node, source, where + "." + k);
        if (!temperature.ok()) return temperature.error();
        segment.temperature = temperature.value();
        has_temperature = true;
      } else if (k == "tilt") {
        Expected<TableTilt> tilt = tilt_from_toml(node, source, where + "." + k);
        if (!tilt.ok()) return tilt.error();
        segment.tilt = tilt.value();
      } else if (k == "offset_m") {
        Expected<Vector3> offset = vector3_from_toml(node, source, where + "." + k);
        if (!offset.ok()) return offset.error();
        segment.offset_m = offset.value();
      } else if (k == "vibration") {
        Expected<LinearVibration> vibration = vibration_from_toml(node, source, where + "." + k);
        if (!vibration.ok()) return vibration.error();
        segment.vibration = vibration.value();
      } else {
        return Error{key_where,
                     "unknown key (known: duration_s, x, y, z, temperature_degC, temperature, "
                     "tilt, offset_m, vibration)"};
      }
    }
    if (!has_duration) return Error{place + ": " + where + ".duration_s", "is missing"};
    plan.segments.push_back(std::move(segment));
  }
  // Every rule was checked with its place above; the plan's own check stays the last word.
  if (Status s = plan.validate(); !s.ok())
    return Error{file + ": " + s.error().where, s.error().what};
  return plan;
}

}  // namespace gyrogate::calib
