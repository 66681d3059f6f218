#include "calib/report/gnuplot_script.hpp"

#include <cerrno>
#include <cmath>
#include <fstream>

#include "base/number_text.hpp"
#include "posix/errno_text.hpp"

namespace gyrogate::calib {

namespace {

// A string gnuplot reads literally: single quotes (no escape but '' inside), no line breaks.
std::string gp_quote(std::string_view text) {
  std::string out = "'";
  for (char c : text) {
    if (c == '\'') {
      out += "''";
    } else if (c == '\n' || c == '\r' || c == '\t') {
      out += ' ';
    } else if (static_cast<unsigned char>(c) < 0x20) {
      continue;
    } else {
      out += c;
    }
  }
  return out + "'";
}

bool plottable(double v, bool log) { return std::isfinite(v) && (!log || v > 0.0); }

Status write_file(const std::filesystem::path& path, std::string_view text) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(text.data(), static_cast<std::streamsize>(text.size()));
  out.close();
  if (!out)
    return Error{path.string(), "cannot write the plot data: " + posix::describe_errno(errno)};
  return Done{};
}

}  // namespace

Expected<std::string> gnuplot_script(const Plot& p, const std::filesystem::path& dir,
                                     std::string_view stem) {
  std::string s;
  s.reserve(1 << 16);
  s += "set terminal svg size " + std::to_string(p.width) + "," + std::to_string(p.height) +
       " font 'sans,11' background rgb 'white' noenhanced\n";
  s += "set encoding utf8\n";
  s += "set title " + gp_quote(p.title) + "\n";
  s += "set xlabel " + gp_quote(p.xlabel) + "\n";
  s += "set ylabel " + gp_quote(p.ylabel) + "\n";
  s += "set grid xtics ytics mxtics mytics lc rgb '#dddddd'\n";
  s += "set key " + p.key + " box opaque\n";
  if (p.x_tight) s += "set autoscale xfix\n";
  if (p.y_range) {
    s += "set yrange [" + format_number("%.9g", p.y_range->first) + ":" +
         format_number("%.9g", p.y_range->second) + "]\n";
  }
  if (p.log_x) s += "set logscale x\nset format x '%g'\n";
  if (p.log_y) s += "set logscale y\nset format y '%.0e'\n";
  s += "set mxtics\nset mytics\n";
  std::vector<std::string> clauses;
  for (std::size_t i = 0; i < p.series.size(); ++i) {
    const Series& line = p.series[i];
    std::string data;
    std::size_t rows = 0;
    for (std::size_t k = 0; k < line.x.size(); ++k) {
      if (!plottable(line.x[k], p.log_x) || !plottable(line.y[k], p.log_y)) continue;
      data += format_number("%.9g", line.x[k]);
      data += ' ';
      data += format_number("%.9g", line.y[k]);
      if (line.style == Style::kErrorBars) {
        const double low = plottable(line.y_low[k], p.log_y) ? line.y_low[k] : line.y[k];
        data += ' ' + format_number("%.9g", low) + ' ' + format_number("%.9g", line.y_high[k]);
      }
      data += '\n';
      ++rows;
    }
    if (rows == 0) continue;  // gnuplot refuses a plot clause without a point
    const std::filesystem::path file = dir / (std::string(stem) + "_" + std::to_string(i) + ".dat");
    if (auto w = write_file(file, data); !w) return w.error();
    std::string clause = gp_quote(file.string());
    const std::string color = " lc rgb " + gp_quote(line.color);
    const std::string width =
        " lw " + format_number("%.2g", line.line_width) + " dt " + std::to_string(line.dash);
    switch (line.style) {
      case Style::kLines:
        clause += " using 1:2 with lines" + width + color;
        break;
      case Style::kSteps:
        clause += " using 1:2 with steps" + width + color;
        break;
      case Style::kErrorBars:
        clause += " using 1:2:3:4 with yerrorbars pt 7 ps 0.5" + width + color;
        break;
    }
    clause += " title " + gp_quote(line.title);
    clauses.push_back(std::move(clause));
  }
  if (clauses.empty()) {
    // Nothing to draw: an empty frame with the labels, so the page still shows the figure.
    s += "set label 1 'no data' at graph 0.5, graph 0.5 center\nset xrange [0:1]\n"
         "set yrange [0:1]\nunset logscale\nplot NaN notitle\n";
    return s;
  }
  s += "plot ";
  for (std::size_t i = 0; i < clauses.size(); ++i) {
    s += clauses[i];
    s += i + 1 < clauses.size() ? ", \\\n     " : "\n";
  }
  return s;
}

}  // namespace gyrogate::calib
