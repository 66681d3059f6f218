// A plot as gnuplot draws it (svg terminal): its series, axes and labels, and the script that
// draws it. Strings put in the script are quoted so that gnuplot takes them literally (its svg
// terminal escapes them in turn). Writes the points' files; otherwise pure.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "base/expected.hpp"

namespace gyrogate::calib {

enum class Style { kLines, kSteps, kErrorBars };

struct Series {
  std::string title;
  std::string color;  // "#rrggbb"
  double line_width = 1.0;
  Style style = Style::kLines;
  std::vector<double> x{}, y{}, y_low{}, y_high{};  // y_low, y_high: kErrorBars only
  int dash = 1;  // gnuplot dash type: 1 solid, 2 dashed, 3 short-dashed
};

struct Plot {
  std::string name;  // names the figure in errors
  std::string title, xlabel, ylabel;
  bool log_x = false, log_y = false;
  int width = 960, height = 440;
  std::string key = "outside right top";  // gnuplot's `set key` position
  bool x_tight = false;                   // x range ends at the data (no rounding to tics)
  std::optional<std::pair<double, double>> y_range;  // unset: autoscale
  std::vector<Series> series;
};

// The script of a plot; each curve's points go to <dir>/<stem>_<i>.dat (gnuplot 5.4 reads data
// files about ten times as fast as inline `$d << EOD` blocks or `plot '-'` from its standard
// input: 0.13 s against 1.4 s for 28 000 points). A point that is not finite (or not > 0 on a log
// axis) is left out; a curve without a point is not drawn; a plot without any curve is an empty
// frame saying "no data". Errors: a points file that cannot be written.
[[nodiscard]] Expected<std::string> gnuplot_script(const Plot& p, const std::filesystem::path& dir,
                                                   std::string_view stem);

}  // namespace gyrogate::calib
