#include "calib/report.hpp"

#include "calib/allan_analysis.hpp"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <set>
#include <sstream>
#include <tuple>
#include <utility>

#include "calib/results_table.hpp"
#include "model/training/lead_response.hpp"
#include "posix/child_process.hpp"
#include "posix/errno_text.hpp"
#include "posix/unique_fd.hpp"

namespace gyrogate::calib {

namespace {

// ---- File descriptors ----------------------------------------------------------------------

bool set_nonblocking(int fd) {
  const int flags = ::fcntl(fd, F_GETFL);
  return flags >= 0 && ::fcntl(fd, F_SETFL, flags | O_NONBLOCK) == 0;
}

std::string errno_text(int e) { return posix::describe_errno(e); }

// ---- Text helpers ----------------------------------------------------------------------------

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

std::string number(double v, const char* format = "%.9g") {
  char text[40];
  std::snprintf(text, sizeof text, format, v);
  return text;
}

std::string sci3(double v) { return number(v, "%.3g"); }

// ---- Plots ------------------------------------------------------------------------------------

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

bool plottable(double v, bool log) { return std::isfinite(v) && (!log || v > 0.0); }

// A directory of our own under the system's temporary directory (TMPDIR or /tmp), removed with
// everything in it when the object is destroyed.
class TempDir {
 public:
  static Expected<TempDir> create(std::string_view stem) {
    std::error_code ec;
    std::filesystem::path base = std::filesystem::temp_directory_path(ec);
    if (ec) base = "/tmp";
    std::string pattern = (base / (std::string(stem) + "-XXXXXX")).string();
    if (::mkdtemp(pattern.data()) == nullptr) {
      return Error{pattern, "cannot create a temporary directory: " + errno_text(errno)};
    }
    return TempDir(std::move(pattern));
  }
  TempDir(TempDir&& other) noexcept : path_(std::exchange(other.path_, {})) {}
  TempDir& operator=(TempDir&&) = delete;
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  ~TempDir() {
    if (!path_.empty()) {
      std::error_code ec;
      std::filesystem::remove_all(path_, ec);
    }
  }
  [[nodiscard]] const std::filesystem::path& path() const { return path_; }

 private:
  explicit TempDir(std::filesystem::path path) : path_(std::move(path)) {}
  std::filesystem::path path_;
};

Status write_file(const std::filesystem::path& path, std::string_view text) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(text.data(), static_cast<std::streamsize>(text.size()));
  out.close();
  if (!out) return Error{path.string(), "cannot write the plot data: " + errno_text(errno)};
  return Done{};
}

// The script of a plot; each curve's points go to <dir>/<stem>_<i>.dat (gnuplot 5.4 reads data
// files about ten times as fast as inline `$d << EOD` blocks or `plot '-'` from its standard
// input: 0.13 s against 1.4 s for 28 000 points).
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
    s += "set yrange [" + number(p.y_range->first) + ":" + number(p.y_range->second) + "]\n";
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
      data += number(line.x[k]);
      data += ' ';
      data += number(line.y[k]);
      if (line.style == Style::kErrorBars) {
        const double low = plottable(line.y_low[k], p.log_y) ? line.y_low[k] : line.y[k];
        data += ' ' + number(low) + ' ' + number(line.y_high[k]);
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
        " lw " + number(line.line_width, "%.2g") + " dt " + std::to_string(line.dash);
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

bool id_char(char c) {
  return std::isalnum(static_cast<unsigned char>(c)) != 0 || c == '_' || c == '-' || c == '.';
}

// gnuplot's SVG made fit to sit inline in a page beside others: the XML prolog dropped, the
// <title> set to the figure's, every id (and every reference to it) prefixed so that ids stay
// unique in the page.
std::string inline_svg(std::string_view svg, std::string_view prefix, std::string_view title) {
  const std::size_t start = svg.find("<svg");
  svg.remove_prefix(start == std::string_view::npos ? 0 : start);
  std::set<std::string, std::less<>> ids;
  for (std::size_t pos = svg.find("id="); pos != std::string_view::npos;
       pos = svg.find("id=", pos + 3)) {
    if (pos == 0 || !std::isspace(static_cast<unsigned char>(svg[pos - 1]))) continue;
    if (pos + 3 >= svg.size()) break;
    const char quote = svg[pos + 3];
    if (quote != '\'' && quote != '"') continue;
    const std::size_t end = svg.find(quote, pos + 4);
    if (end == std::string_view::npos) break;
    ids.emplace(svg.substr(pos + 4, end - pos - 4));
  }
  std::map<std::string, int> emitted;
  std::string out;
  out.reserve(svg.size() + ids.size() * 16);
  for (std::size_t i = 0; i < svg.size(); ++i) {
    const char c = svg[i];
    if (c == 'i' && i > 0 && std::isspace(static_cast<unsigned char>(svg[i - 1])) &&
        svg.substr(i, 3) == "id=" && i + 3 < svg.size() &&
        (svg[i + 3] == '\'' || svg[i + 3] == '"')) {
      const char quote = svg[i + 3];
      const std::size_t end = svg.find(quote, i + 4);
      if (end == std::string_view::npos) {
        out += svg.substr(i);
        break;
      }
      const std::string_view id = svg.substr(i + 4, end - i - 4);
      // gnuplot itself repeats some ids (gnuplot_plot_N for a curve and for its key entry):
      // later repeats get a suffix; references keep pointing at the first.
      const int seen = emitted[std::string(id)]++;
      out += "id=";
      out += quote;
      out += prefix;
      out += id;
      if (seen > 0) out += "_" + std::to_string(seen + 1);
      out += quote;
      i = end;
      continue;
    }
    if (c == '#' && i > 0 && (svg[i - 1] == '\'' || svg[i - 1] == '"' || svg[i - 1] == '(')) {
      std::size_t end = i + 1;
      while (end < svg.size() && id_char(svg[end])) ++end;
      if (ids.contains(svg.substr(i + 1, end - i - 1))) {
        out += '#';
        out += prefix;
        continue;
      }
    }
    out += c;
  }
  const std::string gnuplot_title = "<title>Gnuplot</title>";
  if (const std::size_t t = out.find(gnuplot_title); t != std::string::npos) {
    out.replace(t, gnuplot_title.size(), "<title>" + html_escape(title) + "</title>");
  }
  while (!out.empty() && std::isspace(static_cast<unsigned char>(out.back()))) out.pop_back();
  return out;
}

// ---- The figures ------------------------------------------------------------------------------

constexpr const char* kReferenceColor = "#000000";

const char* method_color(Method m) {
  switch (m) {
    case Method::kRaw:
      return "#a0a0a0";
    case Method::kImprovedElm:
      return "#d62728";
    case Method::kStandardElm:
      return "#ff7f0e";
    case Method::kKalman:
      return "#1f77b4";
    case Method::kWavelet:
      return "#2ca02c";
    case Method::kOurs:
      return "#9467bd";
  }
  return "#000000";
}

// One curve of a time plot: values[i] at time[i], rows [begin, end) of both, decimated.
Series time_series(std::string title, const char* color, double width, std::span<const double> time,
                   std::span<const double> values, std::size_t begin, std::size_t end,
                   std::size_t max_points) {
  Series s{.title = std::move(title), .color = color, .line_width = width};
  const std::vector<std::size_t> keep =
      decimate_min_max(values.subspan(begin, end - begin), max_points);
  s.x.reserve(keep.size());
  s.y.reserve(keep.size());
  for (std::size_t k : keep) {
    s.x.push_back(time[begin + k]);
    s.y.push_back(values[begin + k]);
  }
  return s;
}

struct Figure {
  std::string svg;      // inline <svg>
  std::string caption;  // plain text, escaped when written
};

struct ConditionView {
  std::string name;
  std::span<const double> time;       // test rows
  std::span<const double> reference;  // test rows
  bool moving = false;
};

std::string decimation_note(std::size_t samples, std::size_t max_points) {
  if (samples <= max_points) {
    return "Every sample is drawn (" + std::to_string(samples) + " per series).";
  }
  const std::size_t buckets = std::max<std::size_t>(max_points, 2) / 2;
  return "Min/max decimation: each series of " + std::to_string(samples) + " samples is cut into " +
         std::to_string(buckets) + " buckets of about " +
         number(static_cast<double>(samples) / static_cast<double>(buckets), "%.1f") +
         " samples, each drawn by its minimum and maximum in time order, so the envelope of the "
         "noise is kept (its density is not).";
}

constexpr const char* kDrawOrderNote =
    "Curves are drawn roughest first (by their mean absolute sample-to-sample change), so the "
    "smoother ones stay visible on top; the turntable is drawn last.";

// Mean absolute change between consecutive values: how much a curve covers the ones under it.
double roughness(std::span<const double> v) {
  if (v.size() < 2) return 0.0;
  double sum = 0.0;
  for (std::size_t i = 1; i < v.size(); ++i) sum += std::abs(v[i] - v[i - 1]);
  return sum / static_cast<double>(v.size() - 1);
}

class ReportBuilder {
 public:
  // Plot data files go to `data_dir`, which must outlive the builder.
  ReportBuilder(const ReportInputs& in, const ReportOptions& o,
                const std::filesystem::path& data_dir)
      : in_(in), o_(o), data_dir_(data_dir) {}

  Expected<Figure> render(const Plot& plot, const std::string& caption) {
    ++figures_;
    const std::string stem = "f" + std::to_string(figures_);
    auto script = gnuplot_script(plot, data_dir_, stem);
    if (!script) {
      return Error{"figure '" + plot.name + "'", script.error().message()};
    }
    auto svg = run_gnuplot_svg(o_.gnuplot, script.value(), plot.name, o_.gnuplot_timeout_s);
    if (!svg) return svg.error();
    return Figure{inline_svg(svg.value(), stem + "_", plot.title), caption};
  }

  // Every method's curve over rows [begin, end) of a condition (its output, or with `error` its
  // output minus the turntable), roughest first.
  std::vector<Series> method_curves(const ConditionView& c, const AxisResult& axis, std::size_t ci,
                                    std::size_t begin, std::size_t end, bool error) const {
    std::vector<std::pair<double, Series>> curves;
    std::vector<double> values(c.time.size());
    for (std::size_t mi = 0; mi < kAllMethods.size(); ++mi) {
      const std::span<const double> out = axis.series[mi][ci];
      for (std::size_t i = begin; i < end; ++i) {
        values[i] = error ? out[i] - c.reference[i] : out[i];
      }
      const Method m = kAllMethods[mi];
      curves.emplace_back(
          roughness(std::span<const double>(values).subspan(begin, end - begin)),
          time_series(std::string(to_string(m)), method_color(m), m == Method::kRaw ? 1.0 : 1.3,
                      c.time, values, begin, end, o_.max_points_per_series));
    }
    std::stable_sort(curves.begin(), curves.end(),
                     [](const auto& a, const auto& b) { return a.first > b.first; });
    std::vector<Series> out;
    for (auto& [r, s] : curves) out.push_back(std::move(s));
    return out;
  }

  // Figure 5: the whole test part of one condition and axis.
  Expected<Figure> rate_figure(const ConditionView& c, std::size_t ci, const AxisResult& axis) {
    Plot p;
    p.name = "Figure 5: " + c.name + ", axis " + axis.axis;
    p.title = "Figure 5 (ours): " + c.name + ", axis " + axis.axis +
              ", turntable, raw gyro and compensated rate over the test rows";
    p.xlabel = "time [s]";
    p.ylabel = "rate [deg/s]";
    p.x_tight = true;
    const std::size_t n = c.time.size();
    p.series = method_curves(c, axis, ci, 0, n, false);
    p.series.push_back(time_series("turntable (reference)", kReferenceColor, 1.5, c.time,
                                   c.reference, 0, n, o_.max_points_per_series));
    std::string caption = "Condition " + c.name + ", axis " + axis.axis + ": " + std::to_string(n) +
                          " test samples from t = " + number(c.time.front(), "%.6g") + " s to " +
                          number(c.time.back(), "%.6g") + " s. " +
                          decimation_note(n, o_.max_points_per_series) + " " + kDrawOrderNote;
    if (c.moving) {
      caption +=
          " The reference moves here: a static map of the raw rate (the paper's ELMs) "
          "cannot remove noise without also flattening motion, and the filters lag; the "
          "zooms below show it.";
    }
    return render(p, caption);
  }

  // Figure 5, zoom on a moving condition: rate and error against the turntable, zoom_s around
  // the reference's steepest change.
  Expected<std::vector<Figure>> zoom_figures(const ConditionView& c, std::size_t ci,
                                             const AxisResult& axis) {
    const std::size_t n = c.time.size();
    std::size_t steepest = 0;
    double jump = -1.0;
    for (std::size_t i = 0; i + 1 < n; ++i) {
      const double d = std::abs(c.reference[i + 1] - c.reference[i]);
      if (d > jump) {
        jump = d;
        steepest = i;
      }
    }
    // zoom_s worth of samples (at the mean sample rate of the test rows), centred on the change
    // between samples steepest and steepest + 1, kept inside the test rows.
    const double span_s = c.time.back() - c.time.front();
    const double rate_hz = span_s > 0.0 ? static_cast<double>(n - 1) / span_s : 1.0;
    const auto wanted = static_cast<std::size_t>(std::llround(o_.zoom_s * rate_hz));
    const std::size_t length = std::clamp<std::size_t>(wanted, 2, n);
    const std::size_t centre = steepest + 1;
    const std::size_t begin = std::min(centre > length / 2 ? centre - length / 2 : 0, n - length);
    const std::size_t end = begin + length;
    const std::string window =
        number(c.time[begin], "%.6g") + " s to " + number(c.time[end - 1], "%.6g") + " s";
    const std::string note =
        decimation_note(end - begin, o_.max_points_per_series) + " " + kDrawOrderNote;

    Plot rate;
    rate.name = "Figure 5 zoom: " + c.name + ", axis " + axis.axis;
    rate.title = "Figure 5 (ours), zoom: " + c.name + ", axis " + axis.axis + ", " +
                 number(o_.zoom_s, "%g") + " s around the steepest reference change";
    rate.xlabel = "time [s]";
    rate.ylabel = "rate [deg/s]";
    rate.x_tight = true;
    rate.series = method_curves(c, axis, ci, begin, end, false);
    rate.series.push_back(time_series("turntable (reference)", kReferenceColor, 1.5, c.time,
                                      c.reference, begin, end, o_.max_points_per_series));

    Plot error = rate;
    error.name = "Figure 5 zoom, error: " + c.name + ", axis " + axis.axis;
    error.title = "Figure 5 (ours), zoom: " + c.name + ", axis " + axis.axis +
                  ", error of each method against the turntable";
    error.ylabel = "error: output - turntable [deg/s]";
    error.series = method_curves(c, axis, ci, begin, end, true);
    // A method that fails badly would flatten every other curve to a line: the range is set
    // from the typical error (twice the median over the curves of their 99th percentile of
    // |error|), and the caption names the curves that leave it.
    std::vector<double> p99, peak;
    for (std::size_t mi = 0; mi < kAllMethods.size(); ++mi) {
      std::vector<double> e(end - begin);
      for (std::size_t i = begin; i < end; ++i) {
        e[i - begin] = std::abs(axis.series[mi][ci][i] - c.reference[i]);
      }
      peak.push_back(*std::max_element(e.begin(), e.end()));
      const auto k = static_cast<std::ptrdiff_t>((e.size() - 1) * 99 / 100);
      std::nth_element(e.begin(), e.begin() + k, e.end());
      p99.push_back(e[static_cast<std::size_t>(k)]);
    }
    std::vector<double> sorted = p99;
    std::sort(sorted.begin(), sorted.end());
    const double median = sorted.size() % 2 == 1
                              ? sorted[sorted.size() / 2]
                              : 0.5 * (sorted[sorted.size() / 2 - 1] + sorted[sorted.size() / 2]);
    const double limit = 2.0 * median;
    std::string clipped;
    if (std::isfinite(limit) && limit > 0.0) {
      error.y_range = std::pair{-limit, limit};
      for (std::size_t mi = 0; mi < kAllMethods.size(); ++mi) {
        if (peak[mi] > limit) {
          clipped += std::string(clipped.empty() ? "" : ", ") +
                     std::string(to_string(kAllMethods[mi])) + " (up to " +
                     number(peak[mi], "%.3g") + " deg/s)";
        }
      }
    }
    std::string range_note;
    if (error.y_range) {
      range_note = " The error axis is limited to +-" + number(limit, "%.3g") +
                   " deg/s (twice the median over the curves of their 99th percentile of "
                   "|error|)" +
                   (clipped.empty() ? std::string(".") : "; leaving it: " + clipped + ".");
    }

    std::vector<Figure> figures;
    auto f = render(
        rate, "Zoom on " + c.name + ", axis " + axis.axis + ", " + window + ": the rates. " + note);
    if (!f) return f.error();
    figures.push_back(std::move(f).value());
    f = render(error, "Zoom on " + c.name + ", axis " + axis.axis + ", " + window +
                          ": each output minus the turntable rate (0 is perfect)." + range_note +
                          " " + note);
    if (!f) return f.error();
    figures.push_back(std::move(f).value());
    return figures;
  }

  // Figure 4: best PSO fitness per iteration.
  Expected<Figure> convergence_figure() {
    Plot p;
    p.name = "Figure 4: PSO convergence";
    p.title = "Figure 4 (ours): PSO convergence, best fitness per iteration";
    p.xlabel = "PSO iteration (0: after initialisation)";
    p.ylabel = "best fitness: training-set MSE [(deg/s)^2]";
    p.log_y = true;
    p.width = 900;
    p.height = 420;
    p.x_tight = true;
    bool any_positive = false;
    for (std::size_t a = 0; a < in_.experiment->axes.size(); ++a) {
      const AxisResult& axis = in_.experiment->axes[a];
      for (int which = 0; which < 2; ++which) {
        const std::vector<double>& conv =
            (which == 0 ? axis.improved : axis.standard).search.convergence;
        Series s{.title = std::string(
                              to_string(which == 0 ? Method::kImprovedElm : Method::kStandardElm)) +
                          ", axis " + axis.axis,
                 .color = which == 0 ? "#d62728" : "#ff7f0e",
                 .line_width = 1.5,
                 .style = Style::kSteps,
                 .dash = static_cast<int>(a) + 1};
        for (std::size_t i = 0; i < conv.size(); ++i) {
          s.x.push_back(static_cast<double>(i));
          s.y.push_back(conv[i]);
          any_positive = any_positive || conv[i] > 0.0;
        }
        p.series.push_back(std::move(s));
      }
    }
    if (!any_positive) p.log_y = false;
    std::string caption =
        "Best fitness found so far by the particle swarm after each iteration (entry 0: after "
        "initialisation), log scale; axis y dashed";
    if (in_.experiment->axes.size() > 2) caption += ", axis z short-dashed";
    if (!any_positive) caption += " (linear: no fitness above 0)";
    caption += ". Improved ELM: L, a, b, c searched; ELM (sigmoid): L searched. ";
    for (const AxisResult& axis : in_.experiment->axes) {
      caption += "Axis " + axis.axis + ": improved ELM " +
                 std::to_string(axis.improved.search.convergence.size()) + " entries, " +
                 std::to_string(axis.improved.search.evaluations) + " evaluations, best " +
                 sci3(axis.improved.search.best_fitness_mse) + " (deg/s)^2; ELM " +
                 sci3(axis.standard.search.best_fitness_mse) + " (deg/s)^2. ";
    }
    return render(p, caption);
  }

  // Figure 6: one axis' Allan deviation before and after.
  Expected<Figure> allan_figure(const AllanComparison& c) {
    Plot p;
    p.name = "Figure 6: Allan deviation, axis " + c.axis;
    p.title =
        "Figure 6 (ours): Allan deviation, axis " + c.axis + ", before and after compensation";
    p.xlabel = "cluster time tau [s]";
    p.ylabel = "Allan deviation sigma(tau) [deg/s]";
    p.log_x = p.log_y = true;
    p.width = 900;
    p.height = 520;
    p.key = "inside left bottom";
    for (int side = 0; side < 2; ++side) {
      const AllanCurve& curve = side == 0 ? c.before : c.after;
      const AllanFit& fit = side == 0 ? c.fit_before : c.fit_after;
      const char* color = side == 0 ? "#1f77b4" : "#d62728";
      const std::string label = side == 0 ? "before compensation" : "after compensation";
      Series points{.title = label + " (bars: 68 % chi-squared intervals)",
                    .color = color,
                    .line_width = 1.0,
                    .style = Style::kErrorBars};
      const std::vector<AllanPointConfidence> confidence = allan_point_confidence(curve, &fit);
      for (std::size_t i = 0; i < curve.points.size(); ++i) {
        const AllanPoint& pt = curve.points[i];
        points.x.push_back(pt.tau_s);
        points.y.push_back(pt.adev_dps);
        points.y_low.push_back(confidence[i].interval.low);
        // A bound without a finite limit (one degree of freedom) is drawn at 10 x the point.
        points.y_high.push_back(std::min(confidence[i].interval.high, 10.0 * pt.adev_dps));
      }
      p.series.push_back(std::move(points));
      if (curve.points.empty()) continue;
      Series model{.title = label + ": fitted model",
                   .color = color,
                   .line_width = 1.5,
                   .style = Style::kLines,
                   .dash = 2};
      const double lo = std::log10(curve.points.front().tau_s);
      const double hi = std::log10(curve.points.back().tau_s);
      constexpr int kModelPoints = 200;
      for (int i = 0; i <= kModelPoints; ++i) {
        const double tau = std::pow(10.0, lo + (hi - lo) * i / kModelPoints);
        model.x.push_back(tau);
        model.y.push_back(std::sqrt(model_allan_variance(fit.coefficients, tau)));
      }
      p.series.push_back(std::move(model));
    }
    std::string caption = "Overlapping Allan deviation of axis " + c.axis;
    if (!in_.allan_source.empty()) caption += " (" + in_.allan_source + ")";
    caption += ", before (" + std::to_string(c.before.points.size()) +
               " cluster times) and after (" + std::to_string(c.after.points.size()) +
               ") compensation; error bars: 68.27 % chi-squared intervals with the equivalent "
               "degrees of freedom of each point's noise (NIST SP 1065; docs/gyrocal.md); dashed: "
               "sigma(tau) of the fitted Q, N, B, K, R (weighted non-negative "
               "least squares, relative RMS misfit of sigma^2 " +
               sci3(c.fit_before.relative_rms_misfit) + " before, " +
               sci3(c.fit_after.relative_rms_misfit) + " after).";
    return render(p, caption);
  }

  // Section 6: the lead filter of one axis against its identified sensor, Bode magnitude.
  Expected<Figure> bode_figure(const model::LeadFilter& lead, std::size_t axis,
                               const std::string& name) {
    const model::SensorDynamics& d = lead.sensor[axis];
    const std::span<const double> taps(lead.coefficients[axis].data(),
                                       static_cast<std::size_t>(lead.taps));
    Plot p;
    p.name = "Bode magnitude, axis " + name;
    p.title = "Bode magnitude, axis " + name + ": sensor, lead filter and compensated";
    p.xlabel = "frequency [Hz]";
    p.ylabel = "magnitude [dB]";
    p.log_x = true;
    p.width = 900;
    p.height = 440;
    p.key = "inside left bottom";
    p.x_tight = true;
    p.y_range = std::pair{-12.0, 6.0};
    Series sensor{.title = "raw sensor (identified)", .color = "#1f77b4", .line_width = 1.5};
    Series filter{.title = "lead filter", .color = "#7f7f7f", .line_width = 1.0, .dash = 2};
    Series comp{.title = "compensated (lead filter after the sensor)",
                .color = "#d62728",
                .line_width = 2.0};
    Series bound{.title = "+0.5 dB contract", .color = "#2ca02c", .line_width = 1.0, .dash = 3};
    for (const model::training::BodePoint& b : model::training::bode(d, taps, 300)) {
      sensor.x.push_back(b.frequency_hz);
      sensor.y.push_back(b.sensor_db);
      filter.x.push_back(b.frequency_hz);
      filter.y.push_back(b.lead_db);
      comp.x.push_back(b.frequency_hz);
      comp.y.push_back(b.compensated_db);
      bound.x.push_back(b.frequency_hz);
      bound.y.push_back(0.5);
    }
    for (Series* one : {&sensor, &filter, &comp, &bound}) p.series.push_back(std::move(*one));
    const model::training::LeadResponse r = model::training::lead_response(d, taps);
    return render(p, "Axis " + name + ": sensor order " + std::to_string(d.order) + ", " +
                         number(d.cutoff_hz, "%.1f") + " Hz at " +
                         number(d.sample_rate_hz, "%.0f") +
                         " Hz (identified from the calibration run); compensated flat within "
                         "+-0.5 dB to " +
                         number(r.flat_bandwidth_hz, "%.0f") + " Hz, at most " +
                         number(r.max_gain_db, "%+.2f") + " dB; group delay " +
                         number(r.compensated_group_delay_ms, "%.3f") + " ms (raw " +
                         number(r.raw_group_delay_ms, "%.3f") + ").");
  }

  // Section 6: the step response of raw and ours on the identified sensor.
  Expected<Figure> step_figure(const model::LeadFilter& lead, std::size_t axis,
                               const std::string& name) {
    const model::SensorDynamics& d = lead.sensor[axis];
    const std::span<const double> taps(lead.coefficients[axis].data(),
                                       static_cast<std::size_t>(lead.taps));
    const int samples = static_cast<int>(std::ceil(0.01 * d.sample_rate_hz));  // 10 ms
    const std::vector<double> raw = model::step_response(d.biquad(), samples);
    const std::vector<double> ours = model::training::compensated_step(d, taps, samples);
    Plot p;
    p.name = "Step response, axis " + name;
    p.title = "Step response, axis " + name + ": an instantaneous rate step through the sensor";
    p.xlabel = "time after the step [ms]";
    p.ylabel = "output / step";
    p.width = 900;
    p.height = 400;
    p.key = "inside right bottom";
    p.x_tight = true;
    Series rs{.title = "raw gyro", .color = "#1f77b4", .line_width = 1.5, .style = Style::kSteps};
    Series os{.title = "ours", .color = "#d62728", .line_width = 2.0, .style = Style::kSteps};
    for (int n = 0; n < samples; ++n) {
      const double t_ms = 1000.0 * n / d.sample_rate_hz;
      rs.x.push_back(t_ms);
      rs.y.push_back(raw[static_cast<std::size_t>(n)]);
      os.x.push_back(t_ms);
      os.y.push_back(ours[static_cast<std::size_t>(n)]);
    }
    p.series.push_back(std::move(rs));
    p.series.push_back(std::move(os));
    const model::training::LeadResponse r = model::training::lead_response(d, taps);
    return render(p, "Axis " + name + ": overshoot " +
                         number(r.compensated.overshoot_percent, "%.2f") + " % (raw " +
                         number(r.raw.overshoot_percent, "%.2f") + " %), 10-90 % rise " +
                         number(r.compensated.rise_10_90_ms, "%.3f") + " ms (raw " +
                         number(r.raw.rise_10_90_ms, "%.3f") + "), delay to 50 % " +
                         number(r.compensated.delay_ms, "%.3f") + " ms (raw " +
                         number(r.raw.delay_ms, "%.3f") + "), 2 % settling " +
                         number(r.compensated.settling_ms, "%.3f") + " ms (raw " +
                         number(r.raw.settling_ms, "%.3f") + ").");
  }

 private:
  const ReportInputs& in_;
  const ReportOptions& o_;
  const std::filesystem::path& data_dir_;
  int figures_ = 0;
};

void write_figure(std::ostringstream& html, const Figure& f) {
  html << "<figure>\n"
       << f.svg << "\n<figcaption>" << html_escape(f.caption) << "</figcaption>\n</figure>\n";
}

Status check_inputs(const ReportInputs& in, const ReportOptions& o) {
  if (in.experiment == nullptr) return Error{"experiment", "is null"};
  const ExperimentResult& r = *in.experiment;
  const std::size_t n = r.conditions.size();
  if (r.test_samples.size() != n) {
    return Error{"experiment.test_samples", "has " + std::to_string(r.test_samples.size()) +
                                                " entries for " + std::to_string(n) +
                                                " conditions"};
  }
  if (in.recordings.size() != n) {
    return Error{"recordings", "has " + std::to_string(in.recordings.size()) +
                                   " entries; the experiment has " + std::to_string(n) +
                                   " conditions"};
  }
  if (in.test_begin.size() != n) {
    return Error{"test_begin", "has " + std::to_string(in.test_begin.size()) +
                                   " entries; the experiment has " + std::to_string(n) +
                                   " conditions"};
  }
  for (std::size_t c = 0; c < n; ++c) {
    const std::string where = "recordings[" + std::to_string(c) + "] (" + r.conditions[c] + ")";
    const protocol::Recording* rec = in.recordings[c];
    if (rec == nullptr) return Error{where, "is null"};
    if (!rec->has_reference) return Error{where, "has no turntable reference"};
    if (in.test_begin[c] + r.test_samples[c] > rec->size()) {
      return Error{where, "has " + std::to_string(rec->size()) + " rows; test rows [" +
                              std::to_string(in.test_begin[c]) + ", " +
                              std::to_string(in.test_begin[c] + r.test_samples[c]) +
                              ") do not fit"};
    }
  }
  for (const AxisResult& a : r.axes) {
    if (a.series.size() != kAllMethods.size()) {
      return Error{"experiment.axes." + a.axis + ".series",
                   "is empty or incomplete: run the experiment with keep_series = true"};
    }
    for (std::size_t m = 0; m < kAllMethods.size(); ++m) {
      if (a.series[m].size() != n) {
        return Error{"experiment.axes." + a.axis + ".series",
                     "has no series per condition for " + std::string(to_string(kAllMethods[m]))};
      }
      for (std::size_t c = 0; c < n; ++c) {
        if (a.series[m][c].size() != r.test_samples[c]) {
          return Error{"experiment.axes." + a.axis + ".series[" +
                           std::string(method_key(kAllMethods[m])) + "][" + r.conditions[c] + "]",
                       "has " + std::to_string(a.series[m][c].size()) +
                           " samples; the condition "
                           "has " +
                           std::to_string(r.test_samples[c]) + " test samples"};
        }
      }
    }
  }
  if (o.max_points_per_series < 2) {
    return Error{"max_points_per_series",
                 "is " + std::to_string(o.max_points_per_series) + "; it must be >= 2"};
  }
  if (!(o.zoom_s > 0.0) || !std::isfinite(o.zoom_s)) {
    return Error{"zoom_s", "is " + number(o.zoom_s, "%g") + "; it must be finite and > 0"};
  }
  if (!(o.gnuplot_timeout_s > 0.0) || !std::isfinite(o.gnuplot_timeout_s)) {
    return Error{"gnuplot_timeout_s",
                 "is " + number(o.gnuplot_timeout_s, "%g") + "; it must be finite and > 0"};
  }
  return Done{};
}

constexpr const char* kStyle =
    R"(body { font-family: sans-serif; max-width: 1100px; margin: 2em auto;
  padding: 0 1em; color: #222; line-height: 1.4; }
h1 { font-size: 1.6em; } h2 { margin-top: 2em; border-bottom: 1px solid #ccc; }
table { border-collapse: collapse; margin: 0.5em 0 1.2em; font-size: 0.9em; }
th, td { border: 1px solid #bbb; padding: 0.25em 0.6em; text-align: right; }
th:first-child, td:first-child { text-align: left; }
th { background: #f0f0f0; }
figure { margin: 1.5em 0; }
figure svg { max-width: 100%; height: auto; display: block; }
figcaption { font-size: 0.9em; color: #444; margin-top: 0.3em; }
)";

}  // namespace

// ---- Building blocks -------------------------------------------------------------------------

std::string html_escape(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  for (char c : text) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      case '\'':
        out += "&#39;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

std::string markdown_to_html(std::string_view markdown) {
  // Split into lines, then into blocks at blank lines.
  std::vector<std::vector<std::string_view>> blocks(1);
  while (!markdown.empty()) {
    const std::size_t nl = markdown.find('\n');
    std::string_view line = markdown.substr(0, nl);
    markdown.remove_prefix(nl == std::string_view::npos ? markdown.size() : nl + 1);
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    const bool blank = line.find_first_not_of(" \t") == std::string_view::npos;
    if (blank) {
      if (!blocks.back().empty()) blocks.emplace_back();
    } else {
      blocks.back().push_back(line);
    }
  }
  auto trim = [](std::string_view s) {
    const std::size_t b = s.find_first_not_of(" \t");
    if (b == std::string_view::npos) return std::string_view{};
    return s.substr(b, s.find_last_not_of(" \t") - b + 1);
  };
  auto cells = [&](std::string_view row) {
    row = trim(row);
    if (!row.empty() && row.front() == '|') row.remove_prefix(1);
    if (!row.empty() && row.back() == '|') row.remove_suffix(1);
    std::vector<std::string_view> out;
    for (;;) {
      const std::size_t bar = row.find('|');
      out.push_back(trim(row.substr(0, bar)));
      if (bar == std::string_view::npos) break;
      row.remove_prefix(bar + 1);
    }
    return out;
  };
  auto is_separator = [&](std::string_view row) {
    for (std::string_view c : cells(row)) {
      if (c.empty() || c.find_first_not_of("-: ") != std::string_view::npos) return false;
    }
    return true;
  };
  std::string html;
  for (const auto& block : blocks) {
    if (block.empty()) continue;
    const bool table = std::all_of(block.begin(), block.end(),
                                   [&](std::string_view l) { return trim(l).starts_with('|'); });
    const bool list = std::all_of(block.begin(), block.end(),
                                  [&](std::string_view l) { return trim(l).starts_with("- "); });
    if (table) {
      html += "<table>\n";
      std::size_t first_body = 0;
      if (block.size() >= 2 && is_separator(block[1])) {
        html += "<thead><tr>";
        for (std::string_view c : cells(block[0])) html += "<th>" + html_escape(c) + "</th>";
        html += "</tr></thead>\n";
        first_body = 2;
      }
      html += "<tbody>\n";
      for (std::size_t i = first_body; i < block.size(); ++i) {
        html += "<tr>";
        for (std::string_view c : cells(block[i])) html += "<td>" + html_escape(c) + "</td>";
        html += "</tr>\n";
      }
      html += "</tbody>\n</table>\n";
    } else if (list) {
      html += "<ul>\n";
      for (std::string_view l : block) html += "<li>" + html_escape(trim(l).substr(2)) + "</li>\n";
      html += "</ul>\n";
    } else {
      html += "<p>";
      for (std::size_t i = 0; i < block.size(); ++i) {
        if (i > 0) html += ' ';
        html += html_escape(trim(block[i]));
      }
      html += "</p>\n";
    }
  }
  return html;
}

std::vector<std::size_t> decimate_min_max(std::span<const double> values, std::size_t max_points) {
  const std::size_t n = values.size();
  std::vector<std::size_t> keep;
  max_points = std::max<std::size_t>(max_points, 2);
  if (n <= max_points) {
    keep.resize(n);
    for (std::size_t i = 0; i < n; ++i) keep[i] = i;
    return keep;
  }
  const std::size_t buckets = max_points / 2;
  keep.reserve(2 * buckets);
  for (std::size_t b = 0; b < buckets; ++b) {
    const std::size_t begin = b * n / buckets;
    const std::size_t end = (b + 1) * n / buckets;
    std::size_t lo = begin, hi = begin;
    for (std::size_t i = begin + 1; i < end; ++i) {
      if (values[i] < values[lo]) lo = i;
      if (values[i] > values[hi]) hi = i;
    }
    keep.push_back(std::min(lo, hi));
    if (lo != hi) keep.push_back(std::max(lo, hi));
  }
  return keep;
}

Expected<std::string> run_gnuplot_svg(const std::string& command, std::string_view script,
                                      std::string_view figure, double timeout_s) {
  const std::string where = "figure '" + std::string(figure) + "'";
  const std::string who = "gnuplot command '" + command + "'";
  int in_pair[2];
  if (::socketpair(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0, in_pair) != 0) {
    return Error{where, "cannot create the pipe to " + who + ": " + errno_text(errno)};
  }
  posix::UniqueFd to_child(in_pair[0]), child_in(in_pair[1]);
  int out_pipe[2];
  if (::pipe2(out_pipe, O_CLOEXEC) != 0) {
    return Error{where, "cannot create the pipe from " + who + ": " + errno_text(errno)};
  }
  posix::UniqueFd from_child(out_pipe[0]), child_out(out_pipe[1]);
  int err_pipe[2];
  if (::pipe2(err_pipe, O_CLOEXEC) != 0) {
    return Error{where, "cannot create the pipe from " + who + ": " + errno_text(errno)};
  }
  posix::UniqueFd errors_from_child(err_pipe[0]), child_err(err_pipe[1]);

  posix::ChildOptions options;
  options.stdin_fd = child_in.get();
  options.stdout_fd = child_out.get();
  options.stderr_fd = child_err.get();
  options.search_path = true;
  auto spawned = posix::ChildProcess::spawn({command}, options);
  if (!spawned) {
    return Error{where, who + " could not be started: " + spawned.error().what +
                            " (is gnuplot installed? Debian: apt-get install gnuplot-nox)"};
  }
  posix::ChildProcess child = std::move(spawned).value();
  child_in.reset();
  child_out.reset();
  child_err.reset();
  if (!set_nonblocking(to_child.get()) || !set_nonblocking(from_child.get()) ||
      !set_nonblocking(errors_from_child.get())) {
    return Error{where, "cannot make the pipes of " + who + " non-blocking: " + errno_text(errno)};
  }

  std::string out, err;
  constexpr std::size_t kMaxStderr = 1 << 16;
  std::size_t written = 0;
  if (script.empty()) to_child.reset();
  const auto deadline = std::chrono::steady_clock::now() +
                        std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                            std::chrono::duration<double>(timeout_s));
  char buffer[1 << 16];
  while (from_child.valid() || errors_from_child.valid()) {
    pollfd fds[3];
    nfds_t count = 0;
    int w = -1, o = -1, e = -1;
    if (to_child.valid()) {
      w = static_cast<int>(count);
      fds[count++] = {to_child.get(), POLLOUT, 0};
    }
    if (from_child.valid()) {
      o = static_cast<int>(count);
      fds[count++] = {from_child.get(), POLLIN, 0};
    }
    if (errors_from_child.valid()) {
      e = static_cast<int>(count);
      fds[count++] = {errors_from_child.get(), POLLIN, 0};
    }
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
        deadline - std::chrono::steady_clock::now());
    if (left.count() <= 0) {
      child.signal(SIGKILL);
      return Error{where,
                   who + " did not finish within " + number(timeout_s, "%g") + " s and was killed"};
    }
    const int ready = ::poll(fds, count, static_cast<int>(std::min<long long>(left.count(), 1000)));
    if (ready < 0) {
      if (errno == EINTR) continue;
      return Error{where, "poll on the pipes of " + who + " failed: " + errno_text(errno)};
    }
    if (w >= 0 && (fds[w].revents & (POLLOUT | POLLERR | POLLHUP)) != 0) {
      const std::size_t chunk = std::min<std::size_t>(script.size() - written, 1 << 16);
      const ssize_t n = ::send(to_child.get(), script.data() + written, chunk, MSG_NOSIGNAL);
      if (n > 0) {
        written += static_cast<std::size_t>(n);
        if (written == script.size()) to_child.reset();  // end of file for gnuplot
      } else if (n < 0 && errno != EAGAIN && errno != EWOULDBLOCK && errno != EINTR) {
        to_child.reset();  // gnuplot stopped reading (it failed or quit): read what it said
      }
    }
    for (auto [index, fd, text] :
         {std::tuple{o, &from_child, &out}, std::tuple{e, &errors_from_child, &err}}) {
      if (index < 0 || (fds[index].revents & (POLLIN | POLLERR | POLLHUP)) == 0) continue;
      const ssize_t n = ::read(fd->get(), buffer, sizeof buffer);
      if (n > 0) {
        if (text != &err || err.size() < kMaxStderr)
          text->append(buffer, static_cast<std::size_t>(n));
      } else if (n == 0 || (errno != EAGAIN && errno != EWOULDBLOCK && errno != EINTR)) {
        fd->reset();
      }
    }
  }
  to_child.reset();
  const int status = child.wait();
  auto quoted_stderr = [&] {
    std::string text = err;
    while (!text.empty() && std::isspace(static_cast<unsigned char>(text.back()))) text.pop_back();
    const std::size_t start = text.find_first_not_of(" \t\r\n");
    text = start == std::string::npos ? std::string() : text.substr(start);
    if (text.size() > 2000) text = "..." + text.substr(text.size() - 2000);
    return text.empty() ? std::string(" (no error output)") : ":\n" + text;
  };
  if (status < 0) return Error{where, "waiting for " + who + " failed: " + errno_text(errno)};
  if (WIFSIGNALED(status)) {
    return Error{
        where, who + " was killed by signal " + std::to_string(WTERMSIG(status)) + quoted_stderr()};
  }
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    return Error{where, who + " exited with status " + std::to_string(WEXITSTATUS(status)) +
                            quoted_stderr()};
  }
  if (written != script.size()) {
    return Error{where, who + " stopped reading its script after " + std::to_string(written) +
                            " of " + std::to_string(script.size()) + " bytes" + quoted_stderr()};
  }
  if (out.find("<svg") == std::string::npos) {
    return Error{where, who + " wrote no SVG (" + std::to_string(out.size()) +
                            " bytes on its standard output)" + quoted_stderr()};
  }
  return out;
}

// ---- The page --------------------------------------------------------------------------------

Expected<std::string> render_report_html(const ReportInputs& in, const ReportOptions& o) {
  if (auto s = check_inputs(in, o); !s) return s.error();
  const ExperimentResult& r = *in.experiment;
  auto data_dir = TempDir::create("gyrocal-report");
  if (!data_dir) return Error{"report", data_dir.error().message()};
  ReportBuilder builder(in, o, data_dir.value().path());

  std::vector<ConditionView> views;
  for (std::size_t c = 0; c < r.conditions.size(); ++c) {
    const protocol::Recording& rec = *in.recordings[c];
    ConditionView v;
    v.name = r.conditions[c];
    v.time = std::span<const double>(rec.time_s).subspan(in.test_begin[c], r.test_samples[c]);
    views.push_back(v);
  }

  std::ostringstream html;
  const std::string title = in.title.empty() ? std::string("gyrocal report") : in.title;
  html << "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>"
       << html_escape(title) << "</title>\n<style>\n"
       << kStyle << "</style>\n</head>\n<body>\n"
       << "<h1>" << html_escape(title) << "</h1>\n";

  html << "<p>Conditions, each scored on its test rows against the turntable:</p>\n<ul>\n";
  for (std::size_t c = 0; c < r.conditions.size(); ++c) {
    html << "<li>" << html_escape(r.conditions[c]) << ": ";
    if (r.test_samples[c] == 0) {
      html << "no test rows (not drawn)</li>\n";
      continue;
    }
    html << html_escape(std::to_string(r.test_samples[c]) + " test samples, rows " +
                        std::to_string(in.test_begin[c]) + " to " +
                        std::to_string(in.test_begin[c] + r.test_samples[c] - 1) +
                        ", t = " + number(views[c].time.front(), "%.6g") + " s to " +
                        number(views[c].time.back(), "%.6g") + " s")
         << "</li>\n";
  }
  html << "</ul>\n";

  html << "<h2>1. Compensation error (the paper's Table 1)</h2>\n<h3>Ours</h3>\n"
       << markdown_to_html(format_results(r, TableFormat::kMarkdown)) << "<h3>The paper's</h3>\n"
       << markdown_to_html(paper_table1_markdown());

  html << "<h2>2. Rates over the test rows (the paper's Figure 5)</h2>\n";
  for (std::size_t a = 0; a < r.axes.size(); ++a) {
    if (a > 0 && !o.time_series_both_axes) break;
    const AxisResult& axis = r.axes[a];
    for (std::size_t c = 0; c < r.conditions.size(); ++c) {
      if (r.test_samples[c] == 0) continue;
      const protocol::Recording& rec = *in.recordings[c];
      ConditionView v = views[c];
      v.reference =
          std::span<const double>(rec.ref_dps(a)).subspan(in.test_begin[c], r.test_samples[c]);
      const auto [lo, hi] = std::minmax_element(v.reference.begin(), v.reference.end());
      v.moving = *hi - *lo > 1e-6 && v.reference.size() >= 2;
      auto f = builder.rate_figure(v, c, axis);
      if (!f) return f.error();
      write_figure(html, f.value());
      if (v.moving) {
        auto zooms = builder.zoom_figures(v, c, axis);
        if (!zooms) return zooms.error();
        for (const Figure& z : zooms.value()) write_figure(html, z);
      }
    }
  }

  html << "<h2>3. PSO convergence (the paper's Figure 4)</h2>\n";
  {
    auto f = builder.convergence_figure();
    if (!f) return f.error();
    write_figure(html, f.value());
  }

  html << "<h2>4. Allan deviation (the paper's Figure 6 and Table 3)</h2>\n";
  if (in.allan.empty()) {
    html << "<p>No static recording was analysed: no Allan figure.</p>\n";
  } else {
    if (!in.allan_source.empty()) {
      html << "<p>Source: " << html_escape(in.allan_source) << ".</p>\n";
    }
    for (const AllanComparison& c : in.allan) {
      auto f = builder.allan_figure(c);
      if (!f) return f.error();
      write_figure(html, f.value());
    }
  }
  html << markdown_to_html(allan_table_markdown(in.allan));

  html << "<h2>5. Held-out dynamics: every method against the noise floor</h2>\n";
  if (in.held_out_markdown.empty()) {
    html << "<p>No held-out comparison was run.</p>\n";
  } else {
    if (!in.held_out_source.empty()) {
      html << "<p>" << html_escape(in.held_out_source) << "</p>\n";
    }
    html << markdown_to_html(in.held_out_markdown);
  }

  html << "<h2>6. What ours does to a servo loop: Bode magnitude and step response</h2>\n";
  if (in.lead == nullptr) {
    html << "<p>No schema-2 model was given: no dynamics.</p>\n";
  } else {
    bool any = false;
    for (std::size_t a = 0; a < in.lead_axis_names.size() && a < model::LeadFilter::kMaxAxes; ++a) {
      if (in.lead->sensor[a].none()) continue;
      any = true;
      auto bode = builder.bode_figure(*in.lead, a, in.lead_axis_names[a]);
      if (!bode) return bode.error();
      write_figure(html, bode.value());
      auto step = builder.step_figure(*in.lead, a, in.lead_axis_names[a]);
      if (!step) return step.error();
      write_figure(html, step.value());
    }
    if (!any) html << "<p>No sensor lag was identified: the lead filter is the identity.</p>\n";
  }

  html << "<footer><p>Generated by gyrocal. Figures drawn by gnuplot (svg terminal). MAE in "
          "deg/s, MSE in (deg/s)^2.</p></footer>\n</body>\n</html>\n";
  return html.str();
}

}  // namespace gyrogate::calib
