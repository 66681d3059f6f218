// `gyrocal allan`'s output: per analysed series its Allan curve (every point with tau, the
// deviation, the cluster counts, the noise named, the EDF and the 68.27 % interval) and its
// coefficients Q, N, B, K, R with uncertainties, as Markdown, CSV or JSON. Pure, any thread.
#pragma once

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "calib/allan/allan_analysis.hpp"

namespace gyrogate::calib {

struct AllanSeriesResult {
  std::string axis;    // "x", "y", "z"
  std::string series;  // "raw" or "compensated"
  AllanAnalysis analysis;
};

// Markdown: `facts` as "- key: value" lines, then per series a table of points
// (| tau [s] | m | ADEV [deg/s] | low | high | clusters | terms | noise | EDF |) and a table of
// coefficients (| term | fit | +- 1 sigma | slope method |, datasheet units; a term at zero is
// "0 (< bound)"), then the notes (fit or slope method not available and why).
[[nodiscard]] std::string allan_curve_markdown(const nlohmann::json& facts,
                                               const std::vector<AllanSeriesResult>& results);

// CSV, one row per point, header:
// axis,series,tau_s,cluster_size,adev_dps,adev_low_dps,adev_high_dps,independent_clusters,
// overlapping_terms,edf,noise   (noise: Q, N, B or K). No facts, no coefficients.
[[nodiscard]] std::string allan_curve_csv(const std::vector<AllanSeriesResult>& results);

// JSON: {"recording": facts, "series": [{"axis", "series", "points": [{"tau_s",
// "cluster_size", "adev_dps", "adev_low_dps", "adev_high_dps", "independent_clusters",
// "overlapping_terms", "edf", "noise"}], "fit": {"Q": {"value", "uncertainty", "upper_bound",
// "unit"}, ...} or null, "fit_note", "slope": {"Q": value or null, ...}, "slope_note"}]}.
// Coefficients in datasheet units (calib/allan/allan_fit.hpp); a high bound without a finite limit
// is null.
[[nodiscard]] nlohmann::json allan_curve_json(const nlohmann::json& facts,
                                              const std::vector<AllanSeriesResult>& results);

}  // namespace gyrogate::calib
