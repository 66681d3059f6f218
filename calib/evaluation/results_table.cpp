#include "calib/evaluation/results_table.hpp"

#include "base/number_text.hpp"

#include <cstdio>
#include <sstream>

#include <nlohmann/json.hpp>

namespace gyrogate::calib {

bool parse_table_format(std::string_view name, TableFormat* format) {
  if (name == "markdown" || name == "md") {
    *format = TableFormat::kMarkdown;
  } else if (name == "csv") {
    *format = TableFormat::kCsv;
  } else if (name == "json") {
    *format = TableFormat::kJson;
  } else {
    return false;
  }
  return true;
}

namespace {

std::string markdown(const ExperimentResult& r) {
  std::ostringstream out;
  for (const AxisResult& a : r.axes) {
    out << "Axis " << a.axis << ": MAE [deg/s] and MSE [(deg/s)^2] against the turntable\n\n";
    out << "| condition | test samples | metric |";
    for (Method m : kAllMethods) out << ' ' << to_string(m) << " |";
    out << "\n|---|---|---|";
    for (std::size_t i = 0; i < kAllMethods.size(); ++i) out << "---|";
    out << '\n';
    for (std::size_t c = 0; c < r.conditions.size(); ++c) {
      for (int metric = 0; metric < 2; ++metric) {
        out << "| " << r.conditions[c] << " | " << r.test_samples[c] << " | "
            << (metric == 0 ? "MAE" : "MSE") << " |";
        for (std::size_t m = 0; m < kAllMethods.size(); ++m) {
          const model::training::ErrorStats& s = a.stats[m][c];
          out << ' ' << format_number("%.3g", metric == 0 ? s.mae : s.mse) << " |";
        }
        out << '\n';
      }
    }
    out << "\nimproved ELM: L = " << a.improved.model.hidden_neurons()
        << ", a = " << format_number("%.3g", a.improved.model.activation.a)
        << ", b = " << format_number("%.3g", a.improved.model.activation.b)
        << ", c = " << format_number("%.3g", a.improved.model.activation.c)
        << "; ELM (sigmoid): L = " << a.standard.model.hidden_neurons()
        << "; ours: L = " << a.ours.model.hidden_neurons() << ", " << a.ours.model.layout.delay_taps
        << " taps; Kalman q = " << format_number("%.3g", a.kalman.noise.q_dps2)
        << " (deg/s)^2, r = " << format_number("%.3g", a.kalman.noise.r_dps2) << " (deg/s)^2\n\n";
  }
  return out.str();
}

std::string csv(const ExperimentResult& r) {
  std::ostringstream out;
  out << "axis,condition,test_samples,method,mae_dps,mse_dps2\n";
  for (const AxisResult& a : r.axes) {
    for (std::size_t c = 0; c < r.conditions.size(); ++c) {
      for (std::size_t m = 0; m < kAllMethods.size(); ++m) {
        char line[256];
        std::snprintf(line, sizeof line, "%s,%s,%zu,%s,%.9g,%.9g\n", a.axis.c_str(),
                      r.conditions[c].c_str(), r.test_samples[c],
                      std::string(method_key(kAllMethods[m])).c_str(), a.stats[m][c].mae,
                      a.stats[m][c].mse);
        out << line;
      }
    }
  }
  return out.str();
}

std::string json(const ExperimentResult& r) {
  nlohmann::ordered_json j;
  j["units"] = {{"mae", "deg/s"}, {"mse", "(deg/s)^2"}};
  j["conditions"] = r.conditions;
  j["test_samples"] = r.test_samples;
  for (const AxisResult& a : r.axes) {
    nlohmann::ordered_json axis;
    for (std::size_t m = 0; m < kAllMethods.size(); ++m) {
      nlohmann::ordered_json method;
      for (std::size_t c = 0; c < r.conditions.size(); ++c) {
        method[r.conditions[c]] = {{"mae_dps", a.stats[m][c].mae}, {"mse_dps2", a.stats[m][c].mse}};
        // A simulated recording's floor (docs/formats.md): the method's MSE over it.
        if (c < a.floor_mse_dps2.size() && a.floor_mse_dps2[c] && *a.floor_mse_dps2[c] > 0.0) {
          method[r.conditions[c]]["mse_over_floor"] = a.stats[m][c].mse / *a.floor_mse_dps2[c];
        }
      }
      axis[std::string(method_key(kAllMethods[m]))] = method;
    }
    for (std::size_t c = 0; c < r.conditions.size() && c < a.floor_mse_dps2.size(); ++c) {
      if (a.floor_mse_dps2[c]) axis["floor_mse_dps2"][r.conditions[c]] = *a.floor_mse_dps2[c];
    }
    axis["improved_elm_parameters"] = {{"L", a.improved.model.hidden_neurons()},
                                       {"a", a.improved.model.activation.a},
                                       {"b", a.improved.model.activation.b},
                                       {"c", a.improved.model.activation.c}};
    axis["kalman_noise"] = {{"q_dps2", a.kalman.noise.q_dps2}, {"r_dps2", a.kalman.noise.r_dps2}};
    j["axes"][a.axis] = axis;
  }
  return j.dump(2) + "\n";
}

struct PaperRow {
  const char* condition;
  double mae[4];  // improved ELM, ELM, Kalman, wavelet
  double mse[4];
};
constexpr PaperRow kPaperTable1[] = {
    {"rate_0", {1.87e-3, 6.67e-3, 3.67e-3, 6.40e-3}, {5.70e-6, 5.74e-5, 2.15e-5, 8.10e-5}},
    {"rate_m1", {2.23e-3, 5.90e-3, 1.90e-2, 3.32e-2}, {8.04e-6, 5.64e-5, 3.01e-3, 1.75e-3}},
    {"rate_m20", {1.35e-3, 1.14e-2, 9.50e-1, 3.33e-1}, {1.90e-6, 1.88e-4, 10.08, 1.45e-1}},
};

int paper_column(Method m) {
  switch (m) {
    case Method::kImprovedElm:
      return 0;
    case Method::kStandardElm:
      return 1;
    case Method::kKalman:
      return 2;
    case Method::kWavelet:
      return 3;
    default:
      return -1;
  }
}

}  // namespace

std::optional<PaperFigure> paper_table1(std::string_view condition, Method method) {
  const int col = paper_column(method);
  if (col < 0) return std::nullopt;
  for (const PaperRow& row : kPaperTable1) {
    if (condition == row.condition) return PaperFigure{row.mae[col], row.mse[col]};
  }
  return std::nullopt;
}

std::string paper_table1_markdown() {
  std::ostringstream out;
  out << "The paper's Table 1 (MAE [deg/s], MSE [(deg/s)^2]):\n\n"
      << "| condition | metric | improved ELM | ELM | Kalman | wavelet |\n"
      << "|---|---|---|---|---|---|\n";
  for (const PaperRow& row : kPaperTable1) {
    for (int metric = 0; metric < 2; ++metric) {
      out << "| " << row.condition << " | " << (metric == 0 ? "MAE" : "MSE") << " |";
      for (int m = 0; m < 4; ++m)
        out << ' ' << format_number("%.3g", metric == 0 ? row.mae[m] : row.mse[m]) << " |";
      out << '\n';
    }
  }
  return out.str();
}

std::string format_results(const ExperimentResult& result, TableFormat format) {
  switch (format) {
    case TableFormat::kMarkdown:
      return markdown(result);
    case TableFormat::kCsv:
      return csv(result);
    case TableFormat::kJson:
      return json(result);
  }
  return {};
}

}  // namespace gyrogate::calib
