#include "calib/recording/turntable_plan.hpp"

#include "base/axes.hpp"

#include "base/number_text.hpp"

#include <cmath>
#include <cstdio>

#include "calib/io/toml_document.hpp"

namespace gyrogate::calib {

Expected<TurntablePlan> parse_turntable_plan(std::string_view text, std::string_view source) {
  Expected<toml::table> parsed = parse_toml_document(text, source);
  if (!parsed.ok()) return parsed.error();
  const toml::table& root = parsed.value();
  const std::string file(source);
  TurntablePlan plan;
  for (const auto& [key, node] : root) {
    if (key != "settle_s" && key != "segment") {
      return Error{file + ": " + std::string(key.str()), "unknown key (known: settle_s, segment)"};
    }
  }
  if (const toml::node* n = root.get("settle_s")) {
    const auto v = n->value<double>();
    if (!v || !std::isfinite(*v) || *v < 0.0) {
      return Error{file + ": settle_s", "must be a number >= 0 (seconds)"};
    }
    plan.settle_s = *v;
  }
  const toml::array* segments = root["segment"].as_array();
  if (segments == nullptr || segments->empty()) {
    return Error{file, "has no [[segment]] (each with start_s, end_s, x_dps, y_dps, z_dps)"};
  }
  for (std::size_t i = 0; i < segments->size(); ++i) {
    const std::string where = file + ": segment[" + std::to_string(i + 1) + "]";
    const toml::table* t = (*segments)[i].as_table();
    if (t == nullptr) return Error{where, "is not a table"};
    PlanSegment s;
    for (const auto& [key, node] : *t) {
      const std::string k(key.str());
      const auto v = node.value<double>();
      if (k != "start_s" && k != "end_s" && k != "x_dps" && k != "y_dps" && k != "z_dps") {
        return Error{where + "." + k, "unknown key (known: start_s, end_s, x_dps, y_dps, z_dps)"};
      }
      if (!v || !std::isfinite(*v)) return Error{where + "." + k, "must be a finite number"};
      if (k == "start_s") s.start_s = *v;
      if (k == "end_s") s.end_s = *v;
      if (k == "x_dps") s.rate_dps[0] = *v;
      if (k == "y_dps") s.rate_dps[1] = *v;
      if (k == "z_dps") s.rate_dps[2] = *v;
    }
    if (!t->contains("start_s")) return Error{where + ".start_s", "is missing"};
    if (!t->contains("end_s")) return Error{where + ".end_s", "is missing"};
    if (!(s.end_s > s.start_s + plan.settle_s)) {
      return Error{where + ".end_s", "= " + format_number("%g", s.end_s) +
                                         " s must be after start_s + settle_s = " +
                                         format_number("%g", s.start_s + plan.settle_s) + " s"};
    }
    if (!plan.segments.empty() && s.start_s < plan.segments.back().end_s) {
      return Error{where + ".start_s", "= " + format_number("%g", s.start_s) +
                                           " s overlaps the segment before it (which ends at " +
                                           format_number("%g", plan.segments.back().end_s) + " s)"};
    }
    plan.segments.push_back(s);
  }
  return plan;
}

Expected<std::vector<PlannedRun>> apply_turntable_plan(const protocol::Recording& r,
                                                       const TurntablePlan& plan,
                                                       std::string_view source) {
  if (r.has_reference) {
    return Error{std::string(source), "has reference columns and a plan was given too"};
  }
  std::vector<PlannedRun> runs;
  const double t0 = r.time_s.empty() ? 0.0 : r.time_s.front();
  for (std::size_t i = 0; i < plan.segments.size(); ++i) {
    const PlanSegment& s = plan.segments[i];
    const std::string where = std::string(source) + " segment " + std::to_string(i + 1) + " (" +
                              format_number("%g", s.start_s) + " .. " +
                              format_number("%g", s.end_s) + " s)";
    PlannedRun run;
    run.name = "seg" + std::to_string(i + 1);
    run.start_s = s.start_s;
    run.end_s = s.end_s;
    for (std::size_t a = 0; a < r.axis_count(); ++a) {
      if (!s.rate_dps[a]) {
        return Error{where, std::string("gives no rate for axis ") + std::string(axis_name(a)) +
                                " (" + std::string(axis_name(a)) + "_dps)"};
      }
      run.name +=
          std::string("_") + std::string(axis_name(a)) + format_number("%g", *s.rate_dps[a]);
    }
    protocol::Recording& out = run.recording;
    out.has_z = r.has_z;
    out.has_reference = true;
    out.has_acc = r.has_acc;
    for (std::size_t k = 0; k < r.size(); ++k) {
      const double t = r.time_s[k] - t0;
      if (t < s.start_s + plan.settle_s || t > s.end_s) continue;
      out.time_s.push_back(r.time_s[k]);
      out.temp_degC.push_back(r.temp_degC[k]);
      if (r.has_acc) {
        for (std::size_t a = 0; a < 3; ++a) out.acc_g(a).push_back(r.acc_g(a)[k]);
      }
      for (std::size_t a = 0; a < r.axis_count(); ++a) {
        out.raw_dps(a).push_back(r.raw_dps(a)[k]);
        out.ref_dps(a).push_back(*s.rate_dps[a]);
      }
    }
    if (out.size() < 2) {
      return Error{where, "keeps " + std::to_string(out.size()) +
                              " samples after the settling time; the recording lasts " +
                              format_number("%g", r.time_s.empty() ? 0.0 : r.time_s.back() - t0) +
                              " s"};
    }
    runs.push_back(std::move(run));
  }
  return runs;
}

}  // namespace gyrogate::calib
