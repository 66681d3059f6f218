#include "calib/allan/allan_table.hpp"

#include <cctype>
#include <cstdio>
#include <optional>
#include <sstream>

#include <nlohmann/json.hpp>

namespace gyrogate::calib {

namespace {

std::size_t index_of(AllanTerm term) { return static_cast<std::size_t>(term); }

// The paper's Table 3 (closed-loop test, lab temperature), transcribed from the paper; its ARW
// row is labelled "R" there.
constexpr PaperTable3Row kPaperTable3[] = {
    {AllanTerm::kQuantization,
     "deg/h",
     {"8.35e-4", "7.22e-6", "5.25e-4", "9.81e-6"},
     {8.35e-4, 7.22e-6, 5.25e-4, 9.81e-6}},
    {AllanTerm::kAngleRandomWalk,
     "deg/h^0.5",
     {"1.19e-4", "9.28e-7", "2.88e-4", "4.66e-6"},
     {1.19e-4, 9.28e-7, 2.88e-4, 4.66e-6}},
    {AllanTerm::kBiasInstability,
     "deg/h",
     {"9.91e-3", "9.97e-5", "2.17e-2", "8.83e-4"},
     {9.91e-3, 9.97e-5, 2.17e-2, 8.83e-4}},
    {AllanTerm::kRateRandomWalk,
     "deg/h^1.5",
     {"1.65e-1", "1.57e-3", "3.61e-4", "1.41e-4"},
     {1.65e-1, 1.57e-3, 3.61e-4, 1.41e-4}},
    {AllanTerm::kRateRamp,
     "deg/h^2",
     {"8.60e-1", "8.12e-3", "1.88", "7.28e-2"},
     {8.60e-1, 8.12e-3, 1.88, 7.28e-2}},
};

std::string upper(std::string_view s) {
  std::string out(s);
  for (char& c : out) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  return out;
}

std::string ratio_text(double before, double after) {
  if (!(before > 0.0) || !(after > 0.0)) return "-";
  char text[32];
  std::snprintf(text, sizeof text, "%.3g", before / after);
  return text;
}

// Column of the paper's Table 3 for an axis and a side (0 before, 1 after), or -1.
int paper_column(std::string_view axis, int side) {
  if (axis == "x" || axis == "X") return side;
  if (axis == "y" || axis == "Y") return 2 + side;
  return -1;
}

std::string fit_cell(const AllanFit& fit, AllanTerm term) {
  if (fit.at_zero[index_of(term)]) return "0 (at bound)";
  return format_allan_value(term, fit.coefficients[term]);
}

std::string slope_cell(const SlopeMethodCoefficients& slope, AllanTerm term) {
  const std::optional<double> v = slope[term];
  return v ? format_allan_value(term, *v) : std::string("not found");
}

void header(std::ostringstream& out, const std::vector<AllanComparison>& axes) {
  out << "| term |";
  for (const AllanComparison& a : axes) {
    out << ' ' << upper(a.axis) << " before | " << upper(a.axis) << " after |";
  }
  out << "\n|---|";
  for (std::size_t i = 0; i < axes.size(); ++i) out << "---|---|";
  out << '\n';
}

nlohmann::ordered_json coefficients_json(const AllanCoefficients& c) {
  nlohmann::ordered_json j;
  for (AllanTerm term : kAllanTerms) {
    j[std::string(term_symbol(term))] = to_datasheet_unit(term, c[term]);
  }
  return j;
}

nlohmann::ordered_json slope_json(const SlopeMethodCoefficients& c) {
  nlohmann::ordered_json j;
  for (AllanTerm term : kAllanTerms) {
    const std::optional<double> v = c[term];
    j[std::string(term_symbol(term))] =
        v ? nlohmann::ordered_json(to_datasheet_unit(term, *v)) : nlohmann::ordered_json(nullptr);
  }
  return j;
}

nlohmann::ordered_json side_json(const AllanCurve& curve, const AllanFit& fit,
                                 const SlopeMethodCoefficients& slope) {
  nlohmann::ordered_json j;
  j["fit"] = coefficients_json(fit.coefficients);
  nlohmann::ordered_json at_zero = nlohmann::ordered_json::array();
  for (AllanTerm term : kAllanTerms) {
    if (fit.at_zero[index_of(term)]) at_zero.push_back(std::string(term_symbol(term)));
  }
  j["fit_at_zero"] = at_zero;
  j["fit_points_used"] = fit.points_used;
  j["fit_relative_rms_misfit"] = fit.relative_rms_misfit;
  j["slope"] = slope_json(slope);
  j["sample_rate_hz"] = curve.sample_rate_hz;
  j["samples"] = curve.sample_count;
  j["points"] = curve.points.size();
  return j;
}

Error prefixed(std::string_view side, const Error& e) {
  return Error{std::string(side) + (e.where.empty() ? "" : "." + e.where), e.what};
}

}  // namespace

std::span<const PaperTable3Row> paper_table3() { return kPaperTable3; }

std::string allan_row_label(AllanTerm term) {
  return std::string(term_symbol(term)) + " [" + std::string(datasheet_unit(term)) + "]";
}

std::string format_allan_value(AllanTerm term, double value_in_fit_unit) {
  char text[32];
  std::snprintf(text, sizeof text, "%.3e", to_datasheet_unit(term, value_in_fit_unit));
  return text;
}

Expected<AllanComparison> compare_allan(std::string axis, std::span<const double> raw_dps,
                                        std::span<const double> compensated_dps,
                                        double sample_rate_hz, const AllanOptions& allan,
                                        const AllanFitOptions& fit,
                                        const SlopeMethodOptions& slope) {
  if (raw_dps.size() != compensated_dps.size()) {
    return Error{"compensated_dps", "has " + std::to_string(compensated_dps.size()) +
                                        " samples; the raw series has " +
                                        std::to_string(raw_dps.size())};
  }
  AllanComparison c;
  c.axis = std::move(axis);
  for (int side = 0; side < 2; ++side) {
    const std::string_view name = side == 0 ? "before" : "after";
    auto curve =
        compute_allan_deviation(side == 0 ? raw_dps : compensated_dps, sample_rate_hz, allan);
    if (!curve) return prefixed(name, curve.error());
    auto f = fit_allan_coefficients(curve.value(), fit);
    if (!f) return prefixed(name, f.error());
    // Too few points for the slope method (a short recording): its coefficients are not found.
    auto s = read_slope_method_coefficients(curve.value(), slope);
    (side == 0 ? c.before : c.after) = std::move(curve).value();
    (side == 0 ? c.fit_before : c.fit_after) = f.value();
    (side == 0 ? c.slope_before : c.slope_after) = s ? s.value() : SlopeMethodCoefficients{};
  }
  return c;
}

std::string allan_table_markdown(const std::vector<AllanComparison>& axes) {
  std::ostringstream out;
  if (!axes.empty()) {
    out << "Allan coefficients, weighted non-negative least-squares fit (ours, datasheet "
           "units):\n\n";
    header(out, axes);
    for (AllanTerm term : kAllanTerms) {
      out << "| " << allan_row_label(term) << " |";
      for (const AllanComparison& a : axes) {
        out << ' ' << fit_cell(a.fit_before, term) << " | " << fit_cell(a.fit_after, term) << " |";
      }
      out << '\n';
    }
    out << "\nAllan coefficients, slope method of IEEE Std 952 (ours, datasheet units):\n\n";
    header(out, axes);
    for (AllanTerm term : kAllanTerms) {
      out << "| " << allan_row_label(term) << " |";
      for (const AllanComparison& a : axes) {
        out << ' ' << slope_cell(a.slope_before, term) << " | " << slope_cell(a.slope_after, term)
            << " |";
      }
      out << '\n';
    }
    out << '\n';
  }

  out << "The paper's Table 3 (closed-loop test on its seeker platform, units as printed):\n\n"
      << "| term | X before | X after | Y before | Y after |\n"
      << "|---|---|---|---|---|\n";
  for (const PaperTable3Row& row : kPaperTable3) {
    out << "| " << term_symbol(row.term) << " [" << row.unit << "] |";
    for (std::string_view v : row.printed) out << ' ' << v << " |";
    out << '\n';
  }
  out << '\n';

  if (!axes.empty()) {
    out << "Improvement, before / after (unit-free): our fit and the paper's Table 3:\n\n"
        << "| term |";
    for (const AllanComparison& a : axes) {
      out << ' ' << upper(a.axis) << " ours | " << upper(a.axis) << " paper |";
    }
    out << "\n|---|";
    for (std::size_t i = 0; i < axes.size(); ++i) out << "---|---|";
    out << '\n';
    for (const PaperTable3Row& row : kPaperTable3) {
      out << "| " << term_symbol(row.term) << " |";
      for (const AllanComparison& a : axes) {
        const double before =
            a.fit_before.at_zero[index_of(row.term)] ? 0.0 : a.fit_before.coefficients[row.term];
        const double after =
            a.fit_after.at_zero[index_of(row.term)] ? 0.0 : a.fit_after.coefficients[row.term];
        const int col = paper_column(a.axis, 0);
        out << ' ' << ratio_text(before, after) << " | "
            << (col < 0 ? std::string("-")
                        : ratio_text(row.value[static_cast<std::size_t>(col)],
                                     row.value[static_cast<std::size_t>(col) + 1]))
            << " |";
      }
      out << '\n';
    }
    out << '\n';
  }

  out << "Notes:\n\n"
      << "- The paper prints Q in deg/h, which is not a unit of angle (Q is an angle: sigma = "
         "sqrt(3) Q / tau), so its Q row is not comparable with ours (arcsec); only its "
         "before/after ratio is.\n"
      << "- The paper's deg/h^0.5 is deg/sqrt(h) and its deg/h^1.5 is deg/h/sqrt(h); the paper "
         "labels the angle random walk row \"R\" (as in its Table 2), here N.\n"
      << "- The paper's figures come from a closed-loop test of its seeker's stabilised "
         "platform, ours from the recording named with the table; compare ratios, not "
         "levels.\n"
      << "- \"0 (at bound)\": the fit held that term's square at its bound 0 (the curve does not "
         "show it); \"not found\": the curve has no region of that term's slope.\n";
  return out.str();
}

std::string allan_table_json(const std::vector<AllanComparison>& axes) {
  nlohmann::ordered_json j;
  nlohmann::ordered_json units;
  for (AllanTerm term : kAllanTerms) {
    units[std::string(term_symbol(term))] = std::string(datasheet_unit(term));
  }
  j["units"] = units;
  nlohmann::ordered_json axes_json = nlohmann::ordered_json::object();
  for (const AllanComparison& a : axes) {
    axes_json[a.axis] = {{"before", side_json(a.before, a.fit_before, a.slope_before)},
                         {"after", side_json(a.after, a.fit_after, a.slope_after)}};
  }
  j["axes"] = axes_json;
  nlohmann::ordered_json paper;
  nlohmann::ordered_json paper_units;
  static constexpr const char* kColumns[4] = {"x_before", "x_after", "y_before", "y_after"};
  for (const PaperTable3Row& row : kPaperTable3) {
    const std::string symbol(term_symbol(row.term));
    paper_units[symbol] = std::string(row.unit);
    for (std::size_t i = 0; i < 4; ++i) paper[kColumns[i]][symbol] = row.value[i];
  }
  j["paper_table3"] = {
      {"units_as_printed", paper_units},
      {"note", "closed-loop test; the paper's Q unit (deg/h) is not an angle unit"},
      {"values", paper}};
  return j.dump(2) + "\n";
}

}  // namespace gyrogate::calib
