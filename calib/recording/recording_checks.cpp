#include "calib/recording/recording_checks.hpp"

#include "base/number_text.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace gyrogate::calib {
namespace {}  // namespace

Expected<SampleTiming> check_timing(const ImportedRecording& r, std::optional<double> rate_hz) {
  SampleTiming t;
  const std::size_t n = r.size();
  if (n < 2) return Error{r.source, "needs at least 2 samples to know its sample rate"};
  std::vector<double> steps(n - 1);
  for (std::size_t i = 1; i < n; ++i) steps[i - 1] = r.time_s[i] - r.time_s[i - 1];
  std::vector<double> sorted = steps;
  std::nth_element(sorted.begin(), sorted.begin() + static_cast<std::ptrdiff_t>(sorted.size() / 2),
                   sorted.end());
  t.median_step_s = sorted[sorted.size() / 2];
  if (rate_hz) {
    if (!std::isfinite(*rate_hz) || *rate_hz <= 0.0) {
      return Error{"--rate-hz",
                   "is " + format_number("%.4g", *rate_hz) + "; it must be finite and > 0"};
    }
    t.sample_rate_hz = *rate_hz;
    t.rate_given = true;
  } else {
    t.sample_rate_hz = 1.0 / t.median_step_s;
  }
  const double t0 = r.time_s.front();
  double sum2 = 0.0;
  std::size_t counted = 0;
  for (std::size_t i = 1; i < n; ++i) {
    const double step = steps[i - 1];
    std::string rule;
    if (step > 1.5 * t.median_step_s) {
      rule = "step " + format_number("%.4g", step) + " s > 1.5 x the median step " +
             format_number("%.4g", t.median_step_s) + " s";
    } else if (!r.counter.empty()) {
      const double d = r.counter[i] - r.counter[i - 1];
      if (d != 1.0 && r.counter[i] != 0.0) {
        rule = "frame counter " + format_number("%.4g", r.counter[i - 1]) + " -> " +
               format_number("%.4g", r.counter[i]);
      }
    }
    if (!rule.empty()) {
      t.gaps.push_back({i, r.time_s[i] - t0, step, rule});
      continue;
    }
    const double dev = step - t.median_step_s;
    sum2 += dev * dev;
    t.jitter_max_s = std::max(t.jitter_max_s, std::abs(dev));
    ++counted;
  }
  t.jitter_rms_s = counted > 0 ? std::sqrt(sum2 / static_cast<double>(counted)) : 0.0;
  return t;
}

RowRange longest_gap_free_range(const SampleTiming& t, std::size_t rows) {
  RowRange best{0, 0};
  std::size_t begin = 0;
  for (std::size_t g = 0; g <= t.gaps.size(); ++g) {
    const std::size_t end = g < t.gaps.size() ? t.gaps[g].row : rows;
    if (end - begin > best.end - best.begin) best = {begin, end};
    begin = end;
  }
  return best;
}

MotionCheck check_static(std::span<const double> x) {
  MotionCheck c;
  const std::size_t n = x.size();
  if (n < 20) {
    c.reason.clear();
    return c;
  }
  constexpr std::size_t kSegments = 10;
  std::vector<double> means, vars;
  for (std::size_t s = 0; s < kSegments; ++s) {
    const std::size_t b = n * s / kSegments, e = n * (s + 1) / kSegments;
    double mean = 0.0;
    for (std::size_t i = b; i < e; ++i) mean += x[i];
    mean /= static_cast<double>(e - b);
    double var = 0.0;
    for (std::size_t i = b; i < e; ++i) var += (x[i] - mean) * (x[i] - mean);
    var /= static_cast<double>(e - b - 1);
    means.push_back(mean);
    vars.push_back(var);
  }
  std::vector<double> sorted = vars;
  std::sort(sorted.begin(), sorted.end());
  c.noise_dps = std::sqrt(sorted[kSegments / 2]);
  c.variance_ratio = sorted.front() > 0.0 ? sorted.back() / sorted.front()
                                          : (sorted.back() > 0.0 ? HUGE_VAL : 1.0);
  const auto [lo, hi] = std::minmax_element(means.begin(), means.end());
  c.mean_span_dps = *hi - *lo;
  // Least-squares line over i = 0..n-1.
  const double nd = static_cast<double>(n);
  const double i_mean = (nd - 1.0) / 2.0;
  double x_mean = 0.0;
  for (double v : x) x_mean += v;
  x_mean /= nd;
  double sxy = 0.0, sxx = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const double di = static_cast<double>(i) - i_mean;
    sxy += di * (x[i] - x_mean);
    sxx += di * di;
  }
  c.trend_change_dps = sxy / sxx * (nd - 1.0);
  if (std::abs(c.trend_change_dps) > 3.0 * c.noise_dps) {
    c.reason = "trend: the rate changes by " + format_number("%.4g", c.trend_change_dps) +
               " deg/s over the recording, more than 3 x its noise " +
               format_number("%.4g", c.noise_dps) + " deg/s";
  } else if (c.variance_ratio > 9.0) {
    c.reason = "variance: the noisiest tenth of the recording has " +
               format_number("%.4g", c.variance_ratio) +
               " x the variance of the quietest (limit 9)";
  } else if (c.mean_span_dps > 5.0 * c.noise_dps) {
    c.reason = "variance: the means of its tenths span " + format_number("%.4g", c.mean_span_dps) +
               " deg/s, more than 5 x its noise " + format_number("%.4g", c.noise_dps) + " deg/s";
  }
  c.moving = !c.reason.empty();
  return c;
}

}  // namespace gyrogate::calib
