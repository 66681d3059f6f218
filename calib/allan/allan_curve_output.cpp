#include "calib/allan/allan_curve_output.hpp"

#include "base/number_text.hpp"

#include <cmath>
#include <cstdio>
#include <sstream>

namespace gyrogate::calib {
namespace {

std::string Sci(double v) { return std::isfinite(v) ? format_number("%.4e", v) : "inf"; }

std::string FactText(const nlohmann::json& v) {
  if (v.is_string()) return v.get<std::string>();
  if (v.is_number_float()) return format_number("%.6g", v.get<double>());
  return v.dump();
}

nlohmann::json Finite(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(); }

}  // namespace

std::string allan_curve_markdown(const nlohmann::json& facts,
                                 const std::vector<AllanSeriesResult>& results) {
  std::ostringstream out;
  for (const auto& [key, value] : facts.items())
    out << "- " << key << ": " << FactText(value) << "\n";
  for (const AllanSeriesResult& r : results) {
    const AllanAnalysis& a = r.analysis;
    out << "\n## Axis " << r.axis << " (" << r.series << "): Allan deviation, "
        << a.curve.points.size() << " points, 68.27 % chi-squared intervals\n\n";
    out << "| tau [s] | m | ADEV [deg/s] | low [deg/s] | high [deg/s] | clusters | terms | noise "
           "| EDF |\n|---|---|---|---|---|---|---|---|---|\n";
    for (std::size_t i = 0; i < a.curve.points.size(); ++i) {
      const AllanPoint& p = a.curve.points[i];
      const AllanPointConfidence& c = a.confidence[i];
      out << "| " << format_number("%.6g", p.tau_s) << " | " << p.cluster_size << " | "
          << Sci(p.adev_dps) << " | " << Sci(c.interval.low) << " | " << Sci(c.interval.high)
          << " | " << p.independent_clusters << " | " << p.overlapping_terms << " | "
          << noise_symbol(c.noise) << " | " << format_number("%.6g", c.edf) << " |\n";
    }
    out << "\n| term | fit | +- 1 sigma | slope method |\n|---|---|---|---|\n";
    for (AllanTerm t : kAllanTerms) {
      const auto j = static_cast<std::size_t>(t);
      out << "| " << term_symbol(t) << " [" << datasheet_unit(t) << "] | ";
      if (!a.fit) {
        out << "- | - | ";
      } else if (a.fit->at_zero[j]) {
        out << "0 (at bound) | "
            << (a.uncertainty.upper_bound[j]
                    ? "< " + Sci(to_datasheet_unit(t, *a.uncertainty.upper_bound[j]))
                    : std::string("-"))
            << " | ";
      } else {
        out << Sci(to_datasheet_unit(t, a.fit->coefficients[t])) << " | "
            << (a.uncertainty.standard[j] ? Sci(to_datasheet_unit(t, *a.uncertainty.standard[j]))
                                          : std::string("-"))
            << " | ";
      }
      const std::optional<double> s = a.slope[t];
      out << (s ? Sci(to_datasheet_unit(t, *s)) : std::string("not found")) << " |\n";
    }
    if (!a.fit_note.empty()) out << "\nfit: not available: " << a.fit_note << "\n";
    if (!a.slope_note.empty()) out << "\nslope method: not available: " << a.slope_note << "\n";
  }
  return out.str();
}

std::string allan_curve_csv(const std::vector<AllanSeriesResult>& results) {
  std::ostringstream out;
  out << "axis,series,tau_s,cluster_size,adev_dps,adev_low_dps,adev_high_dps,"
         "independent_clusters,overlapping_terms,edf,noise\n";
  char line[512];
  for (const AllanSeriesResult& r : results) {
    for (std::size_t i = 0; i < r.analysis.curve.points.size(); ++i) {
      const AllanPoint& p = r.analysis.curve.points[i];
      const AllanPointConfidence& c = r.analysis.confidence[i];
      std::snprintf(line, sizeof line, "%s,%s,%.17g,%zu,%.17g,%.17g,%.17g,%zu,%zu,%.6g,%s\n",
                    r.axis.c_str(), r.series.c_str(), p.tau_s, p.cluster_size, p.adev_dps,
                    c.interval.low, c.interval.high, p.independent_clusters, p.overlapping_terms,
                    c.edf, std::string(noise_symbol(c.noise)).c_str());
      out << line;
    }
  }
  return out.str();
}

nlohmann::json allan_curve_json(const nlohmann::json& facts,
                                const std::vector<AllanSeriesResult>& results) {
  nlohmann::json doc;
  doc["recording"] = facts;
  doc["series"] = nlohmann::json::array();
  for (const AllanSeriesResult& r : results) {
    const AllanAnalysis& a = r.analysis;
    nlohmann::json s;
    s["axis"] = r.axis;
    s["series"] = r.series;
    s["sample_rate_hz"] = a.curve.sample_rate_hz;
    s["samples"] = a.curve.sample_count;
    s["points"] = nlohmann::json::array();
    for (std::size_t i = 0; i < a.curve.points.size(); ++i) {
      const AllanPoint& p = a.curve.points[i];
      const AllanPointConfidence& c = a.confidence[i];
      s["points"].push_back({{"tau_s", p.tau_s},
                             {"cluster_size", p.cluster_size},
                             {"adev_dps", p.adev_dps},
                             {"adev_low_dps", c.interval.low},
                             {"adev_high_dps", Finite(c.interval.high)},
                             {"independent_clusters", p.independent_clusters},
                             {"overlapping_terms", p.overlapping_terms},
                             {"edf", c.edf},
                             {"noise", std::string(noise_symbol(c.noise))}});
    }
    nlohmann::json fit, slope;
    for (AllanTerm t : kAllanTerms) {
      const auto j = static_cast<std::size_t>(t);
      const std::string key(term_symbol(t));
      if (a.fit) {
        nlohmann::json term;
        term["value"] = to_datasheet_unit(t, a.fit->coefficients[t]);
        term["uncertainty"] = a.uncertainty.standard[j]
                                  ? nlohmann::json(to_datasheet_unit(t, *a.uncertainty.standard[j]))
                                  : nlohmann::json();
        term["upper_bound"] =
            a.uncertainty.upper_bound[j]
                ? nlohmann::json(to_datasheet_unit(t, *a.uncertainty.upper_bound[j]))
                : nlohmann::json();
        term["at_bound"] = a.fit->at_zero[j];
        term["unit"] = std::string(datasheet_unit(t));
        fit[key] = term;
      }
      const std::optional<double> v = a.slope[t];
      slope[key] = v ? nlohmann::json(to_datasheet_unit(t, *v)) : nlohmann::json();
    }
    s["fit"] = a.fit ? fit : nlohmann::json();
    s["fit_note"] = a.fit_note;
    s["slope"] = slope;
    s["slope_note"] = a.slope_note;
    doc["series"].push_back(s);
  }
  return doc;
}

}  // namespace gyrogate::calib
