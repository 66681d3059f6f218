#include "calib/baselines/kalman_filter.hpp"

#include "base/golden_section.hpp"
#include "base/number_text.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>
#include <utility>
#include <vector>

namespace gyrogate::calib {
namespace {

Status require(bool ok, const char* where, const std::string& what) {
  if (ok) return Done{};
  return Error{where, what};
}

double mean_of(std::span<const double> x) {
  double s = 0.0;
  for (double v : x) s += v;
  return s / static_cast<double>(x.size());
}

// [begin, end) of each independent recording in a concatenated series of n samples.
std::vector<std::pair<std::size_t, std::size_t>> segments_of(std::size_t n,
                                                             std::vector<std::size_t> starts) {
  starts.push_back(0);
  std::sort(starts.begin(), starts.end());
  starts.erase(std::unique(starts.begin(), starts.end()), starts.end());
  std::vector<std::pair<std::size_t, std::size_t>> out;
  for (std::size_t i = 0; i < starts.size(); ++i) {
    out.emplace_back(starts[i], i + 1 < starts.size() ? starts[i + 1] : n);
  }
  return out;
}

// Runs a fresh filter over each segment of raw and returns the MSE against the reference, each
// segment's mean error removed: the filter has no bias state, so a bias (or a scale-factor error
// at a constant rate) is left whatever q is, and with it in the score the cross term between
// that bias and the noise of one realisation, not the noise reduction, would decide q.
// Inputs already checked.
double filtered_mse(std::span<const double> raw, std::span<const double> reference,
                    const std::vector<std::pair<std::size_t, std::size_t>>& segments,
                    const KalmanNoise& noise) {
  double sum = 0.0;
  std::vector<double> e;
  for (const auto& [begin, end] : segments) {
    auto filter = ScalarKalmanFilter::create(noise);
    e.clear();
    for (std::size_t i = begin; i < end; ++i)
      e.push_back(filter.value().update(raw[i]) - reference[i]);
    const double m = mean_of(e);
    for (double v : e) sum += (v - m) * (v - m);
  }
  return sum / static_cast<double>(raw.size());
}

}  // namespace

std::string_view to_string(KalmanNoiseSource source) {
  switch (source) {
    case KalmanNoiseSource::kGiven:
      return "given";
    case KalmanNoiseSource::kAllan:
      return "allan";
    case KalmanNoiseSource::kTrained:
      return "trained";
  }
  return "unknown";
}

Status validate(const KalmanNoise& noise) {
  if (auto st = require(std::isfinite(noise.q_dps2) && noise.q_dps2 >= 0.0, "q_dps2",
                        "process noise variance must be finite and >= 0, got " +
                            format_number("%.6g", noise.q_dps2));
      !st.ok()) {
    return st;
  }
  return require(std::isfinite(noise.r_dps2) && noise.r_dps2 > 0.0, "r_dps2",
                 "measurement noise variance must be finite and > 0, got " +
                     format_number("%.6g", noise.r_dps2));
}

Expected<KalmanNoise> make_kalman_noise(double q_dps2, double r_dps2) {
  KalmanNoise noise{q_dps2, r_dps2, KalmanNoiseSource::kGiven};
  if (auto st = validate(noise); !st.ok()) return st.error();
  return noise;
}

Expected<KalmanNoise> noise_from_allan(double angle_random_walk_dps_per_sqrt_hz,
                                       double rate_random_walk_dps_per_sqrt_s,
                                       double sample_rate_hz, double min_q_over_r) {
  const double n = angle_random_walk_dps_per_sqrt_hz;
  const double k = rate_random_walk_dps_per_sqrt_s;
  const double fs = sample_rate_hz;
  if (!(std::isfinite(n) && n > 0.0)) {
    return Error{"angle_random_walk_dps_per_sqrt_hz",
                 "must be finite and > 0, got " + format_number("%.6g", n)};
  }
  if (!(std::isfinite(k) && k >= 0.0)) {
    return Error{"rate_random_walk_dps_per_sqrt_s",
                 "must be finite and >= 0, got " + format_number("%.6g", k)};
  }
  if (!(std::isfinite(fs) && fs > 0.0)) {
    return Error{"sample_rate_hz", "must be finite and > 0, got " + format_number("%.6g", fs)};
  }
  if (!(std::isfinite(min_q_over_r) && min_q_over_r > 0.0)) {
    return Error{"min_q_over_r",
                 "must be finite and > 0, got " + format_number("%.6g", min_q_over_r)};
  }
  KalmanNoise noise;
  noise.r_dps2 = n * n * fs;
  noise.q_dps2 = std::max(k * k / fs, min_q_over_r * noise.r_dps2);
  noise.source = KalmanNoiseSource::kAllan;
  if (auto st = validate(noise); !st.ok()) return st.error();  // overflow to inf
  return noise;
}

Expected<KalmanSteadyState> kalman_steady_state(const KalmanNoise& noise) {
  if (auto st = validate(noise); !st.ok()) return st.error();
  const double q = noise.q_dps2;
  const double r = noise.r_dps2;
  KalmanSteadyState s;
  // Positive root of P^2 - q P - q r = 0; no cancellation since both terms are >= 0.
  s.p_prior_dps2 = 0.5 * (q + std::sqrt(q * q + 4.0 * q * r));
  s.gain = s.p_prior_dps2 / (s.p_prior_dps2 + r);
  s.p_post_dps2 = s.gain * r;
  s.constant_rate_error_variance_dps2 = s.gain * r / (2.0 - s.gain);
  return s;
}

// ---------------------------------------------------------------------------------------------
// ScalarKalmanFilter

Expected<ScalarKalmanFilter> ScalarKalmanFilter::create(const KalmanNoise& noise) {
  if (auto st = validate(noise); !st.ok()) return st.error();
  return ScalarKalmanFilter(noise, false, std::numeric_limits<double>::quiet_NaN(),
                            std::numeric_limits<double>::infinity());
}

Expected<ScalarKalmanFilter> ScalarKalmanFilter::create(const KalmanNoise& noise, double x0_dps,
                                                        double p0_dps2) {
  if (auto st = validate(noise); !st.ok()) return st.error();
  if (!std::isfinite(x0_dps))
    return Error{"x0_dps", "must be finite, got " + format_number("%.6g", x0_dps)};
  if (!(std::isfinite(p0_dps2) && p0_dps2 >= 0.0)) {
    return Error{"p0_dps2", "must be finite and >= 0, got " + format_number("%.6g", p0_dps2)};
  }
  return ScalarKalmanFilter(noise, true, x0_dps, p0_dps2);
}

double ScalarKalmanFilter::update(double z_dps) {
  if (!std::isfinite(z_dps)) {
    if (initialised_) p_ += noise_.q_dps2;
    gain_ = 0.0;
    return x_;
  }
  if (!initialised_) {
    x_ = z_dps;
    p_ = noise_.r_dps2;
    gain_ = 1.0;
    initialised_ = true;
    return x_;
  }
  const double p_prior = p_ + noise_.q_dps2;
  gain_ = p_prior / (p_prior + noise_.r_dps2);
  x_ += gain_ * (z_dps - x_);
  p_ = (1.0 - gain_) * p_prior;
  return x_;
}

Expected<std::vector<double>> kalman_filter_series(std::span<const double> z_dps,
                                                   const KalmanNoise& noise) {
  if (z_dps.empty()) return Error{"z", "is empty"};
  for (std::size_t i = 0; i < z_dps.size(); ++i) {
    if (!std::isfinite(z_dps[i])) {
      return Error{"z[" + std::to_string(i) + "]",
                   "is not finite (" + format_number("%.6g", z_dps[i]) + ")"};
    }
  }
  auto filter = ScalarKalmanFilter::create(noise);
  if (!filter.ok()) return filter.error();
  std::vector<double> out;
  out.reserve(z_dps.size());
  for (double z : z_dps) out.push_back(filter.value().update(z));
  return out;
}

// ---------------------------------------------------------------------------------------------
// tune_kalman

Expected<KalmanTuning> tune_kalman(std::span<const double> raw_dps,
                                   std::span<const double> reference_dps,
                                   const KalmanTuningOptions& options) {
  if (raw_dps.size() != reference_dps.size()) {
    return Error{"reference", "has " + std::to_string(reference_dps.size()) + " samples, raw has " +
                                  std::to_string(raw_dps.size())};
  }
  if (raw_dps.size() < 3) {
    return Error{"raw", "needs at least 3 samples, got " + std::to_string(raw_dps.size())};
  }
  for (std::size_t i = 0; i < raw_dps.size(); ++i) {
    if (!std::isfinite(raw_dps[i])) {
      return Error{"raw[" + std::to_string(i) + "]",
                   "is not finite (" + format_number("%.6g", raw_dps[i]) + ")"};
    }
    if (!std::isfinite(reference_dps[i])) {
      return Error{"reference[" + std::to_string(i) + "]",
                   "is not finite (" + format_number("%.6g", reference_dps[i]) + ")"};
    }
  }
  const auto& o = options;
  if (!(std::isfinite(o.log10_q_over_r_min) && std::isfinite(o.log10_q_over_r_max) &&
        o.log10_q_over_r_min < o.log10_q_over_r_max)) {
    return Error{"options.log10_q_over_r_min", "must be finite and below log10_q_over_r_max, got " +
                                                   format_number("%.6g", o.log10_q_over_r_min) +
                                                   " and " +
                                                   format_number("%.6g", o.log10_q_over_r_max)};
  }
  if (!(std::isfinite(o.grid_step_log10) && o.grid_step_log10 > 0.0 &&
        (o.log10_q_over_r_max - o.log10_q_over_r_min) / o.grid_step_log10 <= 1e6)) {
    return Error{"options.grid_step_log10", "must be > 0 and give at most 1e6 grid points, got " +
                                                format_number("%.6g", o.grid_step_log10)};
  }
  if (!(std::isfinite(o.tolerance_log10) && o.tolerance_log10 > 0.0)) {
    return Error{"options.tolerance_log10",
                 "must be finite and > 0, got " + format_number("%.6g", o.tolerance_log10)};
  }
  if (o.max_golden_iterations < 0) {
    return Error{"options.max_golden_iterations",
                 "must be >= 0, got " + std::to_string(o.max_golden_iterations)};
  }

  const std::size_t n = raw_dps.size();
  for (std::size_t start : o.segment_starts) {
    if (start >= n) {
      return Error{"options.segment_starts", "start " + std::to_string(start) +
                                                 " is beyond the series' " + std::to_string(n) +
                                                 " samples"};
    }
  }
  const auto segments = segments_of(n, o.segment_starts);
  std::vector<double> residual(n);
  for (std::size_t i = 0; i < n; ++i) residual[i] = raw_dps[i] - reference_dps[i];
  const double bias = mean_of(residual);
  double var = 0.0;
  double raw_mse = 0.0;
  for (const auto& [begin, end] : segments) {
    const double segment_mean =
        mean_of(std::span<const double>(residual).subspan(begin, end - begin));
    for (std::size_t i = begin; i < end; ++i) {
      var += (residual[i] - segment_mean) * (residual[i] - segment_mean);
      raw_mse += residual[i] * residual[i];
    }
  }
  var /= static_cast<double>(n);
  raw_mse /= static_cast<double>(n);
  if (!(var > 0.0)) {
    return Error{"raw", "raw - reference has zero variance: no noise to filter"};
  }
  const double r = var;
  const double log10_r = std::log10(r);

  KalmanTuning result;
  double best_log10_q = 0.0;
  double best_mse = std::numeric_limits<double>::infinity();
  auto evaluate = [&](double log10_q) {
    const KalmanNoise noise{std::pow(10.0, log10_q), r, KalmanNoiseSource::kTrained};
    const double mse = filtered_mse(raw_dps, reference_dps, segments, noise);
    ++result.evaluations;
    if (mse < best_mse) {
      best_mse = mse;
      best_log10_q = log10_q;
    }
    return mse;
  };

  // Coarse grid over log10(q).
  const double lo = log10_r + o.log10_q_over_r_min;
  const double hi = log10_r + o.log10_q_over_r_max;
  const int steps = static_cast<int>(std::ceil((hi - lo) / o.grid_step_log10 - 1e-9));
  for (int i = 0; i <= steps; ++i) evaluate(std::min(hi, lo + i * o.grid_step_log10));

  // Golden section on [best - step, best + step], clipped to the range.
  (void)golden_section(evaluate, std::max(lo, best_log10_q - o.grid_step_log10),
                       std::min(hi, best_log10_q + o.grid_step_log10), o.max_golden_iterations,
                       o.tolerance_log10);

  result.noise = KalmanNoise{std::pow(10.0, best_log10_q), r, KalmanNoiseSource::kTrained};
  result.training_mse_dps2 = best_mse;
  result.raw_mse_dps2 = raw_mse;
  result.residual_mean_dps = bias;
  result.at_lower_bound = best_log10_q <= lo + o.tolerance_log10;
  return result;
}

}  // namespace gyrogate::calib
