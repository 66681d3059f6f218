#include "model/training/lead_filter_fit.hpp"

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include <Eigen/Dense>

namespace gyrogate::model {

namespace {

// The sums of one block of rows: A = D'D, c = D'y, yy = y'y, rows.
struct BlockSums {
  Eigen::MatrixXd a;
  Eigen::VectorXd c;
  double yy = 0.0;
  double rows = 0.0;
};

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

}  // namespace

std::size_t lead_fit_min_rows(const LeadFitOptions& o) {
  return static_cast<std::size_t>(std::max(o.validation_blocks, 2)) *
         static_cast<std::size_t>(std::max(o.taps, 2)) * 4U;
}

Expected<LeadFitResult> fit_lead_filter(std::span<const LeadFitSeries> series,
                                        const LeadFitOptions& o) {
  if (auto s = check(series, o); !s) return s.error();
  std::size_t total = 0;
  for (const LeadFitSeries& s : series) total += s.end - s.begin;
  const int g = o.taps - 1;  // free coefficients
  const int blocks = o.validation_blocks;

  LeadFitResult result;
  result.filter = LeadFilter::identity(o.axes);
  result.filter.taps = o.taps;
  bool any = false;
  for (int a = 0; a < o.axes; ++a) {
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
        BlockSums& b = sums[index * static_cast<std::size_t>(blocks) / total];
        b.a.selfadjointView<Eigen::Lower>().rankUpdate(d);
        b.c += y * d;
        b.yy += y * y;
        b.rows += 1.0;
      }
    }
    BlockSums all{Eigen::MatrixXd::Zero(g, g), Eigen::VectorXd::Zero(g)};
    for (const BlockSums& b : sums) {
      all.a += b.a;
      all.c += b.c;
      all.yy += b.yy;
      all.rows += b.rows;
    }
    // The solution of the normal equations (lower triangle `lower`, right side `rhs`, over
    // `rows` rows) with the noise-gain penalty mu: with coefficients[0] = 1 - sum g,
    //   sum_k coefficients[k]^2 = (1 - 1'g)^2 + g'g, whose gradient adds mu rows (11' + I) g
    //   to the left side and mu rows 1 to the right.
    const auto solve = [&](const Eigen::MatrixXd& lower, const Eigen::VectorXd& rhs, double rows,
                           double mu) -> Expected<Eigen::VectorXd> {
      Eigen::MatrixXd full = lower.selfadjointView<Eigen::Lower>();
      full.array() += mu * rows;
      // A ridge of 1e-9 of the mean diagonal: a smooth noiseless rate makes the differences
      // nearly dependent; it changes nothing measurable otherwise.
      full.diagonal().array() += mu * rows + 1e-9 * full.diagonal().mean();
      Eigen::LDLT<Eigen::MatrixXd> ldlt(full);
      if (ldlt.info() != Eigen::Success) {
        return Error{std::string("axis ") + "xyz"[a], "the lead filter's equations are singular"};
      }
      return Eigen::VectorXd(ldlt.solve((rhs.array() + mu * rows).matrix()));
    };
    const auto noise_gain = [](const Eigen::VectorXd& x) {
      return std::pow(1.0 - x.sum(), 2) + x.squaredNorm();
    };
    // The solution under the smallest penalty (to 0.2 %) that meets the bound. mu is in
    // (deg/s)^2, like the MSE it is added to; as mu grows the solution tends to the mean of the
    // taps, whose gain 1 / taps meets every bound, so the search ends.
    const auto bounded = [&](const Eigen::MatrixXd& lower, const Eigen::VectorXd& rhs,
                             double rows) -> Expected<Eigen::VectorXd> {
      auto x = solve(lower, rhs, rows, 0.0);
      if (!x || noise_gain(x.value()) <= o.max_noise_gain) return x;
      double lo = 0.0, hi = 1e-9;
      for (x = solve(lower, rhs, rows, hi); x && noise_gain(x.value()) > o.max_noise_gain;
           x = solve(lower, rhs, rows, hi)) {
        lo = hi;
        hi *= 10.0;
      }
      while (x && lo > 0.0 && hi > 1.002 * lo) {
        const double mid = std::sqrt(lo * hi);
        auto m = solve(lower, rhs, rows, mid);
        if (!m) return m;
        if (noise_gain(m.value()) <= o.max_noise_gain) {
          hi = mid;
          x = std::move(m);
        } else {
          lo = mid;
        }
      }
      return x;
    };
    result.noise_gain[static_cast<std::size_t>(a)] = 1.0;
    if (all.a.diagonal().sum() == 0.0) continue;  // a raw rate that never changes: no filter
    double sse_identity = 0.0, sse_filter = 0.0;
    for (const BlockSums& b : sums) {
      auto fold = bounded(all.a - b.a, all.c - b.c, all.rows - b.rows);
      if (!fold) return fold.error();
      const Eigen::VectorXd& x = fold.value();
      const Eigen::MatrixXd ab = b.a.selfadjointView<Eigen::Lower>();
      sse_identity += b.yy;
      sse_filter += b.yy - 2.0 * x.dot(b.c) + x.dot(ab * x);
    }
    const auto ai = static_cast<std::size_t>(a);
    result.blocked_mse_identity_dps2[ai] = sse_identity / all.rows;
    result.blocked_mse_filter_dps2[ai] = sse_filter / all.rows;
    result.kept[ai] = sse_filter < (1.0 - o.min_gain) * sse_identity;
    if (!result.kept[ai]) continue;
    auto x = bounded(all.a, all.c, all.rows);
    if (!x) return x.error();
    auto& c = result.filter.coefficients[ai];
    c[0] = 1.0 - x.value().sum();
    for (int k = 1; k <= g; ++k) c[static_cast<std::size_t>(k)] = x.value()(k - 1);
    result.noise_gain[ai] = noise_gain(x.value());
    any = true;
  }
  if (!any) result.filter = LeadFilter::identity(o.axes);
  return result;
}

}  // namespace gyrogate::model
