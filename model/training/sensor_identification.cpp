#include "model/training/sensor_identification.hpp"

#include <cmath>
#include <limits>
#include <string>

#include "base/golden_section.hpp"

namespace gyrogate::model::training {

namespace {

double sse(std::span<const LeadFitSeries> series, int axis, const Biquad& q) {
  double sum = 0.0;
  for (const LeadFitSeries& s : series) {
    const std::span<const double> raw = s.raw_dps[axis];
    const std::span<const double> desired = s.desired_dps[axis];
    if (s.end == 0) continue;
    const double x0 = desired[0];
    double x1 = x0, x2 = x0, y1 = x0, y2 = x0;
    for (std::size_t n = 0; n < s.end; ++n) {
      const double x = desired[n];
      const double y = q.b0 * x + q.b1 * x1 + q.b2 * x2 - q.a1 * y1 - q.a2 * y2;
      x2 = x1;
      x1 = x;
      y2 = y1;
      y1 = y;
      if (n >= s.begin) sum += (raw[n] - y) * (raw[n] - y);
    }
  }
  return sum;
}

struct Best {
  double cutoff_per_sample = 0.0;
  double sse = 0.0;
};

// The cutoff (cycles per sample) of the given order with the least SSE.
Best best_cutoff(std::span<const LeadFitSeries> series, int axis, int order) {
  constexpr double kLow = 0.002, kHigh = 0.49;
  constexpr int kScan = 40;
  const auto at = [&](double log_fc) {
    return sse(series, axis, lowpass_biquad(order, std::exp(log_fc)));
  };
  const double lo = std::log(kLow), hi = std::log(kHigh);
  const double step = (hi - lo) / (kScan - 1);
  int best = 0;
  double best_sse = std::numeric_limits<double>::infinity();
  for (int i = 0; i < kScan; ++i) {
    const double e = at(lo + step * i);
    if (e < best_sse) {
      best_sse = e;
      best = i;
    }
  }
  // Golden section on [best - 1, best + 1] scan points.
  const auto [a, b] = golden_section(at, lo + step * std::max(best - 1, 0),
                                     lo + step * std::min(best + 1, kScan - 1), 40, 1e-5);
  const double x = 0.5 * (a + b);
  const double fx = at(x);
  if (fx <= best_sse) return {std::exp(x), fx};
  return {std::exp(lo + step * best), best_sse};
}

}  // namespace

Expected<SensorIdentification> identify_sensor(std::span<const LeadFitSeries> series, int axes,
                                               double sample_rate_hz, double min_gain) {
  if (axes < 1 || axes > LeadFilter::kMaxAxes) return Error{"axes", "must be in [1, 3]"};
  if (!std::isfinite(sample_rate_hz) || sample_rate_hz <= 0.0) {
    return Error{"sample_rate_hz", "must be finite and > 0"};
  }
  if (!(min_gain >= 0.0 && min_gain < 1.0)) return Error{"min_gain", "must be in [0, 1)"};
  std::size_t rows = 0;
  for (std::size_t k = 0; k < series.size(); ++k) {
    const LeadFitSeries& s = series[k];
    for (int a = 0; a < axes; ++a) {
      if (s.raw_dps[a].size() < s.end || s.desired_dps[a].size() < s.end || s.begin > s.end) {
        return Error{"series " + std::to_string(k), "rows [begin, end) must lie in every axis"};
      }
    }
    rows += s.end - s.begin;
  }
  if (rows == 0) return Error{"series", "no row to identify the sensor's dynamics on"};
  SensorIdentification id;
  for (int a = 0; a < axes; ++a) {
    const auto ai = static_cast<std::size_t>(a);
    const double none = sse(series, a, Biquad{});
    const Best first = best_cutoff(series, a, 1);
    const Best second = best_cutoff(series, a, 2);
    id.mse_none_dps2[ai] = id.mse_chosen_dps2[ai] = none / static_cast<double>(rows);
    int order = 0;
    Best chosen{0.0, none};
    if (first.sse < (1.0 - min_gain) * none) {
      order = 1;
      chosen = first;
    }
    // Both orders have one free parameter: the better fit wins.
    if (second.sse < (1.0 - min_gain) * none && second.sse < first.sse) {
      order = 2;
      chosen = second;
    }
    if (order == 0) continue;
    id.sensor[ai] =
        SensorDynamics{order, chosen.cutoff_per_sample * sample_rate_hz, sample_rate_hz};
    id.mse_chosen_dps2[ai] = chosen.sse / static_cast<double>(rows);
  }
  return id;
}

}  // namespace gyrogate::model::training
