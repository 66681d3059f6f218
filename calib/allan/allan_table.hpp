// Allan coefficients of a static recording before and after compensation, in the shape of the
// paper's Table 3 (rows Q, N, B, K, R; columns X before | X after | Y before | Y after), with the
// paper's own Table 3 beside ours.
//
// Units. Our figures are printed in the datasheet units of calib/allan/allan_fit.hpp
// (datasheet_unit): Q in arcsec, N in deg/sqrt(h), B in deg/h, K in deg/h/sqrt(h), R in deg/h^2.
// The paper's figures are printed as the paper prints them, with its unit labels: Q in "deg/h" (not
// a unit of angle, so the paper's Q row cannot be compared with ours), N in deg/h^0.5 (=
// deg/sqrt(h)), B in deg/h, K in deg/h^1.5 (= deg/h/sqrt(h)), R in deg/h^2. The paper's Table 3
// comes from a closed-loop test on its seeker platform, ours from whatever recording the caller
// analysed, so only the before/after ratios (unit-free, Q included) compare like with like.
//
// Every function here is pure (no shared state) and may be called from any thread.
#pragma once

#include <array>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "base/expected.hpp"
#include "calib/allan/allan_fit.hpp"
#include "calib/allan/allan_variance.hpp"

namespace gyrogate::calib {

// One gyro axis: the Allan curves of its raw and of its compensated static recording, and the
// coefficients read from each by the weighted fit and by the slope method (fit units, see
// AllanCoefficients).
struct AllanComparison {
  std::string axis;  // "x", "y": printed upper case in column heads ("X before")
  AllanCurve before, after;
  AllanFit fit_before, fit_after;
  SlopeMethodCoefficients slope_before, slope_after;
};

// Computes an AllanComparison from the raw and the compensated rate of one axis of a static
// recording (same length, deg/s, at sample_rate_hz). Errors: those of compute_allan_deviation and
// fit_allan_coefficients, `where` prefixed by "before" or "after", or the two series differing in
// length. A curve too short for the slope method gives slope coefficients all "not found".
[[nodiscard]] Expected<AllanComparison> compare_allan(
    std::string axis, std::span<const double> raw_dps, std::span<const double> compensated_dps,
    double sample_rate_hz, const AllanOptions& allan = {}, const AllanFitOptions& fit = {},
    const SlopeMethodOptions& slope = {});

// The paper's Table 3 as printed: per term, its unit label and its four figures in the order
// X before, X after, Y before, Y after, as the paper writes them ("8.35e-4") and as numbers.
struct PaperTable3Row {
  AllanTerm term;
  std::string_view unit;  // the paper's unit label, ASCII: "deg/h", "deg/h^0.5", ...
  std::array<std::string_view, 4> printed;
  std::array<double, 4> value;
};
[[nodiscard]] std::span<const PaperTable3Row> paper_table3();

// "Q [arcsec]", "N [deg/sqrt(h)]", ...: the row label of our tables (datasheet unit).
[[nodiscard]] std::string allan_row_label(AllanTerm term);

// A figure as printed in our tables: "%.3e" of the value in the datasheet unit.
[[nodiscard]] std::string format_allan_value(AllanTerm term, double value_in_fit_unit);

// Markdown, in this order, each table preceded by a one-line caption and followed by a blank
// line:
//  1. the weighted fit: rows Q, N, B, K, R (label with the datasheet unit), two columns per axis
//     in the given order ("X before | X after | ..."); a term the fit held at zero is printed
//     "0 (at bound)";
//  2. the slope method, same shape, "not found" where a coefficient has no region;
//  3. the paper's Table 3 in its units as printed;
//  4. the before/after ratio per term: ours (fit) and the paper's, per axis ("X ours | X paper");
//     "-" where a ratio is undefined (a zero figure) or the paper has no such axis;
//  then notes: the paper's Q unit, its closed-loop setting, its label "R" for the ARW row.
// Axes other than "x"/"y" get no paper columns in table 4. An empty `axes` gives only the paper's
// table and the notes.
[[nodiscard]] std::string allan_table_markdown(const std::vector<AllanComparison>& axes);

// The same content as JSON: {"units": {...}, "axes": {"x": {"before": {"fit": {...},
// "fit_at_zero": [...], "slope": {...}, "points": n}, "after": {...}}}, "paper_table3": {...}},
// coefficients in datasheet units keyed "Q".."R" (null where the slope method found none).
[[nodiscard]] std::string allan_table_json(const std::vector<AllanComparison>& axes);

}  // namespace gyrogate::calib
