// The experiment's results in the shape of the paper's Table 1 (condition x method, MAE and MSE
// against the turntable), as Markdown, CSV or JSON, and the paper's own Table 1 to print beside.
#pragma once

#include <optional>
#include <string>
#include <string_view>

#include "calib/evaluation/experiment.hpp"

namespace gyrogate::calib {

enum class TableFormat { kMarkdown, kCsv, kJson };
[[nodiscard]] bool parse_table_format(std::string_view name, TableFormat* format);

// All axes in one document. Units: MAE in deg/s, MSE in (deg/s)^2.
[[nodiscard]] std::string format_results(const ExperimentResult& result, TableFormat format);

// The paper's Table 1 (MAE, MSE for 0, -1 and -20 deg/s; improved ELM, ELM, Kalman, wavelet),
// as Markdown.
[[nodiscard]] std::string paper_table1_markdown();

// The condition's MAE/MSE of the paper for `method`, if the paper reports it. Condition names
// the paper knows: "rate_0", "rate_m1", "rate_m20".
struct PaperFigure {
  double mae_dps;
  double mse_dps2;
};
[[nodiscard]] std::optional<PaperFigure> paper_table1(std::string_view condition, Method method);

}  // namespace gyrogate::calib
