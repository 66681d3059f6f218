#include "calib/report/report.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <optional>
#include <sstream>
#include <utility>

#include "calib/allan/allan_analysis.hpp"
#include "calib/evaluation/results_table.hpp"
#include "calib/report/decimation.hpp"
#include "calib/report/gnuplot_process.hpp"
#include "calib/report/gnuplot_script.hpp"
#include "calib/report/html_text.hpp"
#include "calib/report/svg_inline.hpp"
#include "model/training/lead_response.hpp"
#include "posix/temp_directory.hpp"

namespace gyrogate::calib {

namespace {

std::string number(double v, const char* format = "%.9g") {
  char text[40];
  std::snprintf(text, sizeof text, format, v);
  return text;
}

std::string sci3(double v) { return number(v, "%.3g"); }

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

// ---- The page --------------------------------------------------------------------------------

Expected<std::string> render_report_html(const ReportInputs& in, const ReportOptions& o) {
  if (auto s = check_inputs(in, o); !s) return s.error();
  const ExperimentResult& r = *in.experiment;
  auto data_dir = posix::TempDirectory::create("gyrocal-report");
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
