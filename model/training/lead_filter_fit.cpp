#include "model/training/lead_filter_fit.hpp"

#include <algorithm>
#include <cmath>
#include <complex>
#include <numbers>
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "base/axes.hpp"
#include "model/training/barrier_solver.hpp"
#include "model/training/sensor_identification.hpp"

namespace gyrogate::model::training {

namespace {

// The sums of one block of rows in the free coefficients g_k = coefficients[k], k in [1, taps)
// (coefficients[0] = 1 - sum g): with d_k = raw[n - k] - raw[n] and y = desired - raw,
// A = D'D, c = D'y, yy = y'y.
struct BlockSums {
  Eigen::MatrixXd a;
  Eigen::VectorXd c;
  double yy = 0.0;
  double rows = 0.0;
};

// The design aims a little inside the contracts, so that the dense check of lead_response()
// (between the design grid's frequencies) passes.
constexpr double kGainMarginDb = 0.02;
constexpr double kStepMargin = 5e-4;    // 0.05 points: an identified cutoff a few Hz off
constexpr double kErrorMargin = 0.005;  // the error bound aimed 0.5 % inside

Status check(std::span<const LeadFitSeries> series, const LeadFitOptions& o) {
  if (o.axes < 1 || o.axes > LeadFilter::kMaxAxes) return Error{"axes", "must be in [1, 3]"};
  if (o.taps < 2 || o.taps > LeadFilter::kMaxTaps) {
    return Error{"taps", "must be in [2, 32], got " + std::to_string(o.taps)};
  }
  if (o.validation_blocks < 2 || o.validation_blocks > 100) {
    return Error{"validation_blocks", "must be in [2, 100]"};
  }
  if (!(o.min_gain >= 0.0 && o.min_gain < 1.0)) return Error{"min_gain", "must be in [0, 1)"};
  if (!(o.max_noise_gain >= 1.0) || !std::isfinite(o.max_noise_gain)) {
    return Error{"max_noise_gain", "must be finite and >= 1"};
  }
  if (!std::isfinite(o.sample_rate_hz) || o.sample_rate_hz <= 0.0) {
    return Error{"sample_rate_hz", "must be finite and > 0"};
  }
  if (!(o.contracts.max_gain_db > kGainMarginDb) || !std::isfinite(o.contracts.max_gain_db)) {
    return Error{"contracts.max_gain_db", "must be finite and > 0.02 dB"};
  }
  if (!(o.contracts.overshoot_margin_points >= 0.0) || !(o.contracts.settling_margin_s >= 0.0)) {
    return Error{"contracts", "the overshoot and settling margins must be >= 0"};
  }
  if (!(o.contracts.max_error_over_raw >= 1.0) || !std::isfinite(o.contracts.max_error_over_raw)) {
    return Error{"contracts.max_error_over_raw", "must be finite and >= 1"};
  }
  if (!(o.lag_weight >= 0.0) || !std::isfinite(o.lag_weight)) {
    return Error{"lag_weight", "must be finite and >= 0"};
  }
  if (o.frequency_grid < 16 || o.frequency_grid > 4096) {
    return Error{"frequency_grid", "must be in [16, 4096]"};
  }
  std::size_t rows = 0;
  for (std::size_t k = 0; k < series.size(); ++k) {
    const LeadFitSeries& s = series[k];
    const std::size_t length = s.raw_dps[0].size();
    for (int a = 0; a < o.axes; ++a) {
      if (s.raw_dps[a].size() != length || s.desired_dps[a].size() != length) {
        return Error{"series " + std::to_string(k),
                     "every axis needs raw and desired rates of the same length"};
      }
    }
    if (s.begin > s.end || s.end > length) {
      return Error{"series " + std::to_string(k), "rows [begin, end) must lie in the series"};
    }
    rows += s.end - s.begin;
  }
  if (rows < lead_fit_min_rows(o)) {
    return Error{"series", "too few rows (" + std::to_string(rows) + ") for the lead filter's fit"};
  }
  return Done{};
}

// Per block (contiguous, of about equal rows over all series in order) of axis a.
std::vector<BlockSums> block_sums(std::span<const LeadFitSeries> series, int a, int taps,
                                  int blocks) {
  const int g = taps - 1;
  std::size_t total = 0;
  for (const LeadFitSeries& s : series) total += s.end - s.begin;
  std::vector<BlockSums> sums(static_cast<std::size_t>(blocks),
                              BlockSums{Eigen::MatrixXd::Zero(g, g), Eigen::VectorXd::Zero(g)});
  Eigen::VectorXd d(g);
  std::size_t index = 0;  // over every fitted row, in order
  for (const LeadFitSeries& s : series) {
    const std::span<const double> raw = s.raw_dps[a];
    for (std::size_t r = s.begin; r < s.end; ++r, ++index) {
      for (int k = 1; k <= g; ++k) {
        const std::size_t past = r >= static_cast<std::size_t>(k) ? r - k : 0;
        d(k - 1) = raw[past] - raw[r];
      }
      const double y = s.desired_dps[a][r] - raw[r];
      BlockSums& b =
          sums[index * static_cast<std::size_t>(blocks) / std::max<std::size_t>(total, 1)];
      b.a.selfadjointView<Eigen::Lower>().rankUpdate(d);
      b.c += y * d;
      b.yy += y * y;
      b.rows += 1.0;
    }
  }
  return sums;
}

BlockSums total(const std::vector<BlockSums>& sums) {
  BlockSums all{Eigen::MatrixXd::Zero(sums[0].a.rows(), sums[0].a.cols()),
                Eigen::VectorXd::Zero(sums[0].c.size())};
  for (const BlockSums& b : sums) {
    all.a += b.a;
    all.c += b.c;
    all.yy += b.yy;
    all.rows += b.rows;
  }
  return all;
}

// The contracts as constraints on g (ConvexProblem without its objective).
ConvexProblem contract_constraints(const SensorDynamics& sensor, const LeadFitOptions& o) {
  const int g = o.taps - 1;
  const Biquad q = sensor.biquad();
  ConvexProblem p;
  // Gain and error disks at frequency_grid frequencies in (0, Nyquist), each scaled to radius 1:
  // |C| / max_gain <= 1 (rows [0, m)) and |C - 1| / (error_bound |S - 1|) <= 1 (rows [m, 2m)),
  // with C = S + sum_k g_k S E_k, E_k = e^{-j 2 pi f k} - 1. (At Nyquist S = 0: both hold for
  // every g.)
  const int m = o.frequency_grid - 1;
  p.disk_u.resize(2 * m, g);
  p.disk_v.resize(2 * m, g);
  p.disk_u0.resize(2 * m);
  p.disk_v0.resize(2 * m);
  p.disk_radius = Eigen::VectorXd::Ones(2 * m);

  const double max_gain = std::pow(10.0, (o.contracts.max_gain_db - kGainMarginDb) / 20.0);
  const double error_bound = std::max(1.0, o.contracts.max_error_over_raw - kErrorMargin);
  for (int i = 0; i < m; ++i) {
    const double f = 0.5 * (i + 1) / o.frequency_grid;
    const std::complex<double> s = frequency_response(q, f);
    for (int k = 1; k <= g; ++k) {
      const std::complex<double> e = s * (std::polar(1.0, -2.0 * std::numbers::pi * f * k) - 1.0);
      p.disk_u(i, k - 1) = e.real() / max_gain;
      p.disk_v(i, k - 1) = e.imag() / max_gain;
    }
    p.disk_u0(i) = s.real() / max_gain;
    p.disk_v0(i) = s.imag() / max_gain;
    const double r = error_bound * std::abs(s - 1.0);
    for (int k = 0; k < g; ++k) {
      p.disk_u(m + i, k) = p.disk_u(i, k) * max_gain / r;
      p.disk_v(m + i, k) = p.disk_v(i, k) * max_gain / r;
    }
    p.disk_u0(m + i) = (s.real() - 1.0) / r;
    p.disk_v0(m + i) = s.imag() / r;
  }
  // Step: s_C[n] = s_S[n] + sum_k g_k (s_S[n - k] - s_S[n]), s_S = 0 before the step.
  const LeadResponse raw = lead_response(sensor, std::vector<double>{1.0}, o.contracts);
  const double rate = sensor.sample_rate_hz;
  const int settle_raw = static_cast<int>(std::lround(raw.raw.settling_ms * rate / 1000.0));
  const int settle_allowed =
      settle_raw + static_cast<int>(std::floor(o.contracts.settling_margin_s * rate + 1e-9));
  const int length = std::max(settle_allowed, settle_raw) + o.taps + 64;
  const std::vector<double> step = step_response(q, length);
  const double peak = 1.0 + raw.raw.overshoot_percent / 100.0 +
                      o.contracts.overshoot_margin_points / 100.0 - kStepMargin;
  const double band = 0.02 - kStepMargin;
  std::vector<std::pair<Eigen::VectorXd, double>> rows;  // a' g <= b
  for (int n = 0; n < length; ++n) {
    Eigen::VectorXd row(g);
    const double sn = step[static_cast<std::size_t>(n)];
    for (int k = 1; k <= g; ++k) {
      row(k - 1) = (n >= k ? step[static_cast<std::size_t>(n - k)] : 0.0) - sn;
    }
    // The raw (g = 0) meets each row with room to spare, or nearly so; max(.., 1e-9) keeps it
    // strictly inside where it sits on a bound (no looser than the contract by more than 1e-9).
    const double upper = n >= settle_allowed ? std::min(peak, 1.0 + band) : peak;
    rows.emplace_back(row, std::max(upper - sn, 1e-9));
    if (n >= settle_allowed) rows.emplace_back(-row, std::max(sn - (1.0 - band), 1e-9));
  }
  p.linear_a.resize(static_cast<Eigen::Index>(rows.size()), g);
  p.linear_b.resize(static_cast<Eigen::Index>(rows.size()));
  for (std::size_t r = 0; r < rows.size(); ++r) {
    p.linear_a.row(static_cast<Eigen::Index>(r)) = rows[r].first.transpose();
    p.linear_b(static_cast<Eigen::Index>(r)) = rows[r].second;
  }
  // Noise: (1 - 1'g)^2 + g'g <= max_noise_gain.
  p.has_ellipsoid = true;
  p.ellipsoid_q = Eigen::MatrixXd::Identity(g, g) + Eigen::MatrixXd::Ones(g, g);
  p.ellipsoid_q1 = Eigen::VectorXd::Constant(g, -2.0);
  p.ellipsoid_c = 1.0 - o.max_noise_gain;
  return p;
}

// Points from which the barrier may start, the first strictly inside every contract is taken (the
// identity sits on the noise and error bounds):
//  - F = 1 - a/2 + 1.5 a z^-1 - a z^-2, a = 0.01: to first order it lowers the white-noise gain
//    (by a), the lag at DC (by a / 2 samples) and the gain at Nyquist (by 3 a); inside when the
//    error bound leaves a few per cent;
//  - F = 1 - e + e z^-1, e = 1e-4: a hair of smoothing, inside the noise bound and, for an error
//    bound a little above 1, inside the error bounds too.
std::vector<Eigen::VectorXd> interior_starts(Eigen::Index free) {
  std::vector<Eigen::VectorXd> starts;
  if (free < 2) return starts;
  Eigen::VectorXd lead = Eigen::VectorXd::Zero(free);
  lead(0) = 1.5 * 0.01;
  lead(1) = -0.01;
  Eigen::VectorXd smooth = Eigen::VectorXd::Zero(free);
  smooth(0) = 1e-4;
  return {lead, smooth};
}

// The constrained fit: g minimising the run's MSE relative to the identity's plus the lag term
// (lower triangle of A) over `rows` rows.
Expected<Eigen::VectorXd> solve(ConvexProblem& p, const Eigen::MatrixXd& lower,
                                const Eigen::VectorXd& c, double yy, double rows, char axis,
                                double raw_lag, double lag_weight) {
  // MSE(g) = (yy - 2 c'g + g'A g) / rows, scaled by the identity's MSE (yy / rows) so that the
  // barrier's gap is relative.
  const double scale = yy > 0.0 ? 1.0 / yy : 1.0 / std::max(rows, 1.0);
  p.objective_h = 2.0 * scale * Eigen::MatrixXd(lower.selfadjointView<Eigen::Lower>());
  p.objective_g = -2.0 * scale * c;
  // + lag_weight (lag / raw_lag)^2, lag = raw_lag + sum_k k g_k the compensated group delay at
  // DC [samples].
  Eigen::VectorXd k(c.size());
  for (Eigen::Index i = 0; i < c.size(); ++i) k(i) = static_cast<double>(i + 1);
  p.objective_h += 2.0 * lag_weight * k * k.transpose() / (raw_lag * raw_lag);
  p.objective_g += 2.0 * lag_weight * k / raw_lag;
  // No start inside: Error "start" (the caller keeps the identity); any other failure names the
  // axis.
  for (const Eigen::VectorXd& start : interior_starts(lower.rows())) {
    auto r = solve_barrier(p, start, BarrierOptions{1e-8, 1.0, 20.0, 60});
    if (r) return std::move(r.value().x);
    if (r.error().where != "start") {
      return Error{std::string("axis ") + axis, "lead filter design: " + r.error().message()};
    }
  }
  return Error{"start", "no known point lies inside the contracts"};
}

double noise_gain(const Eigen::VectorXd& x) { return std::pow(1.0 - x.sum(), 2) + x.squaredNorm(); }

std::vector<double> coefficients_of(const Eigen::VectorXd& x) {
  std::vector<double> c(static_cast<std::size_t>(x.size() + 1));
  c[0] = 1.0 - x.sum();
  for (Eigen::Index k = 0; k < x.size(); ++k) c[static_cast<std::size_t>(k + 1)] = x(k);
  return c;
}

std::string contract_failure(const LeadResponse& r, const ResponseContracts& c) {
  if (r.max_gain_db > c.max_gain_db + 1e-9)
    return "its gain reached " + std::to_string(r.max_gain_db) + " dB";
  return "its step response missed the overshoot or settling contract";
}

}  // namespace

std::size_t lead_fit_min_rows(const LeadFitOptions& o) {
  return static_cast<std::size_t>(std::max(o.validation_blocks, 2)) *
         static_cast<std::size_t>(std::max(o.taps, 2)) * 4U;
}

Expected<LeadFitResult> fit_lead_filter(std::span<const LeadFitSeries> series,
                                        const LeadFitOptions& o) {
  if (auto s = check(series, o); !s) return s.error();
  auto identified = identify_sensor(series, o.axes, o.sample_rate_hz, o.min_gain);
  if (!identified)
    return Error{"sensor identification: " + identified.error().where, identified.error().what};
  const SensorIdentification& id = identified.value();

  LeadFitResult result;
  result.filter = LeadFilter::identity(o.axes);
  result.filter.taps = o.taps;
  bool any = false;
  for (int a = 0; a < o.axes; ++a) {
    const auto ai = static_cast<std::size_t>(a);
    const char axis = axis_name(ai)[0];
    result.noise_gain[ai] = 1.0;
    result.filter.sensor[ai] = id.sensor[ai];
    if (id.sensor[ai].none()) {
      result.why[ai] = "no sensor lag identified";
      continue;
    }
    result.response[ai] = lead_response(id.sensor[ai], std::vector<double>{1.0}, o.contracts);
    if (o.contracts.max_error_over_raw <= 1.0) {
      result.why[ai] =
          "max_error_over_raw is 1: the identity meets the error bound with equality at "
          "every frequency, and under the white-noise bound a filter that undoes lag gives "
          "it back as error somewhere (a bound of 1.01 buys 0.15 of 1.62 samples on the "
          "STIM300; --lead-max-error-over-raw, docs/model.md)";
      continue;
    }
    const std::vector<BlockSums> sums = block_sums(series, a, o.taps, o.validation_blocks);
    const BlockSums all = total(sums);
    if (all.a.diagonal().sum() == 0.0) {  // a raw rate that never changes: no filter
      result.why[ai] = "the raw rate never changes";
      continue;
    }
    ConvexProblem p = contract_constraints(id.sensor[ai], o);
    const double raw_lag = result.response[ai].raw_group_delay_ms * o.sample_rate_hz / 1000.0;
    double sse_identity = 0.0, sse_filter = 0.0;
    bool no_start = false;
    for (const BlockSums& b : sums) {
      auto fold = solve(p, all.a - b.a, all.c - b.c, all.yy - b.yy, all.rows - b.rows, axis,
                        raw_lag, o.lag_weight);
      if (!fold && fold.error().where == "start") {
        no_start = true;
        break;
      }
      if (!fold) return fold.error();
      const Eigen::VectorXd& x = fold.value();
      const Eigen::MatrixXd ab = b.a.selfadjointView<Eigen::Lower>();
      sse_identity += b.yy;
      sse_filter += b.yy - 2.0 * x.dot(b.c) + x.dot(ab * x);
    }
    if (no_start) {
      result.why[ai] = "no known filter lies inside the contracts (the error bound is too tight)";
      continue;
    }
    result.blocked_mse_identity_dps2[ai] = sse_identity / all.rows;
    result.blocked_mse_filter_dps2[ai] = sse_filter / all.rows;
    if (!(sse_filter < (1.0 - o.min_gain) * sse_identity)) {
      result.why[ai] = "the filter did not lower the blocked validation's MSE by " +
                       std::to_string(100.0 * o.min_gain) + " %";
      continue;
    }
    auto x = solve(p, all.a, all.c, all.yy, all.rows, axis, raw_lag, o.lag_weight);
    if (!x && x.error().where == "start") {
      result.why[ai] = "no known filter lies inside the contracts (the error bound is too tight)";
      continue;
    }
    if (!x) return x.error();
    const std::vector<double> c = coefficients_of(x.value());
    const LeadResponse response = lead_response(id.sensor[ai], c, o.contracts);
    if (!response.meets_contracts) {
      result.why[ai] =
          "the designed filter missed a contract (" + contract_failure(response, o.contracts) + ")";
      continue;
    }
    result.kept[ai] = true;
    result.response[ai] = response;
    std::copy(c.begin(), c.end(), result.filter.coefficients[ai].begin());
    result.noise_gain[ai] = noise_gain(x.value());
    any = true;
  }
  if (!any) {
    const auto sensors = result.filter.sensor;
    result.filter = LeadFilter::identity(o.axes);
    result.filter.sensor = sensors;
  }
  return result;
}

Expected<LeadFilter> design_lead_filter(
    std::span<const LeadFitSeries> series,
    const std::array<SensorDynamics, LeadFilter::kMaxAxes>& sensor, const LeadFitOptions& o) {
  if (auto s = check(series, o); !s) return s.error();
  LeadFilter filter = LeadFilter::identity(o.axes);
  filter.taps = o.taps;
  bool any = false;
  for (int a = 0; a < o.axes; ++a) {
    const auto ai = static_cast<std::size_t>(a);
    filter.sensor[ai] = sensor[ai];
    // As fit_lead_filter: an error bound of 1 leaves the identity.
    if (sensor[ai].none() || o.contracts.max_error_over_raw <= 1.0) continue;
    if (auto v = sensor[ai].validate(); !v)
      return Error{"sensor[" + std::to_string(a) + "]." + v.error().where, v.error().what};
    const BlockSums all = total(block_sums(series, a, o.taps, 1));
    if (all.a.diagonal().sum() == 0.0) continue;
    ConvexProblem p = contract_constraints(sensor[ai], o);
    const double raw_lag = lead_response(sensor[ai], std::vector<double>{1.0}).raw_group_delay_ms *
                           o.sample_rate_hz / 1000.0;
    auto x = solve(p, all.a, all.c, all.yy, all.rows, axis_name(static_cast<std::size_t>(a))[0],
                   raw_lag, o.lag_weight);
    if (!x && x.error().where == "start") continue;  // nothing known inside: the identity
    if (!x) return x.error();
    const std::vector<double> c = coefficients_of(x.value());
    std::copy(c.begin(), c.end(), filter.coefficients[ai].begin());
    any = true;
  }
  if (!any) {
    const auto sensors = filter.sensor;
    filter = LeadFilter::identity(o.axes);
    filter.sensor = sensors;
  }
  return filter;
}

}  // namespace gyrogate::model::training
