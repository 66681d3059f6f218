#include "calib/allan/allan_fit_uncertainty.hpp"

#include <Eigen/Dense>
#include <cmath>
#include <vector>

namespace gyrogate::calib {
namespace {

// d sigma^2 / d (coefficient^2) of `term` at tau.
double BasisOf(AllanTerm term, double tau_s) {
  AllanCoefficients unit;
  unit[term] = 1.0;
  return model_allan_variance(unit, tau_s);
}

// sd of the fitted square of each term in `terms`, or empty if singular.
std::vector<double> SquareSd(const std::vector<AllanTerm>& terms,
                             const std::vector<const AllanPoint*>& points,
                             const std::vector<double>& weight) {
  const auto k = static_cast<Eigen::Index>(terms.size());
  Eigen::MatrixXd f = Eigen::MatrixXd::Zero(k, k);
  for (std::size_t i = 0; i < points.size(); ++i) {
    Eigen::VectorXd row(k);
    for (Eigen::Index j = 0; j < k; ++j) {
      row(j) = BasisOf(terms[static_cast<std::size_t>(j)], points[i]->tau_s);
    }
    f += weight[i] * row * row.transpose();
  }
  // Scale to unit diagonal before inverting: the bases differ by many orders of magnitude.
  const Eigen::VectorXd d = f.diagonal().cwiseSqrt();
  for (Eigen::Index j = 0; j < k; ++j) {
    if (!(d(j) > 0.0)) return {};
  }
  const Eigen::MatrixXd scaled = d.cwiseInverse().asDiagonal() * f * d.cwiseInverse().asDiagonal();
  Eigen::FullPivLU<Eigen::MatrixXd> lu(scaled);
  if (!lu.isInvertible()) return {};
  const Eigen::MatrixXd cov = lu.inverse();
  std::vector<double> sd;
  for (Eigen::Index j = 0; j < k; ++j) {
    const double v = cov(j, j) / (d(j) * d(j));
    if (!(v >= 0.0) || !std::isfinite(v)) return {};
    sd.push_back(std::sqrt(v));
  }
  return sd;
}

}  // namespace

AllanCoefficientUncertainty allan_fit_uncertainty(const AllanCurve& curve, const AllanFit& fit,
                                                  const AllanFitOptions& options,
                                                  std::span<const double> edf) {
  AllanCoefficientUncertainty out;
  if (edf.size() != curve.points.size()) return out;
  std::vector<const AllanPoint*> points;
  std::vector<double> weight;
  for (std::size_t i = 0; i < curve.points.size(); ++i) {
    const AllanPoint& p = curve.points[i];
    const double s2 = p.avar_dps2();
    if (p.independent_clusters < options.min_independent_clusters || !(s2 > 0.0) ||
        !std::isfinite(s2) || !(edf[i] > 0.0)) {
      continue;
    }
    double model = model_allan_variance(fit.coefficients, p.tau_s);
    if (!(model > 0.0)) model = s2;
    points.push_back(&p);
    weight.push_back(edf[i] / (2.0 * model * model));
  }
  if (points.empty()) return out;
  std::vector<AllanTerm> found;
  for (AllanTerm t : kAllanTerms) {
    const auto j = static_cast<std::size_t>(t);
    if (options.fit_term[j] && !fit.at_zero[j] && fit.coefficients[t] > 0.0) found.push_back(t);
  }
  if (!found.empty()) {
    const std::vector<double> sd = SquareSd(found, points, weight);
    for (std::size_t j = 0; j < sd.size(); ++j) {
      out.standard[static_cast<std::size_t>(found[j])] = sd[j] / (2.0 * fit.coefficients[found[j]]);
    }
  }
  for (AllanTerm t : kAllanTerms) {
    const auto j = static_cast<std::size_t>(t);
    if (!options.fit_term[j] || out.standard[j] ||
        !(fit.at_zero[j] || fit.coefficients[t] <= 0.0)) {
      continue;
    }
    std::vector<AllanTerm> with = found;
    with.push_back(t);
    const std::vector<double> sd = SquareSd(with, points, weight);
    if (!sd.empty()) out.upper_bound[j] = std::sqrt(sd.back());
  }
  return out;
}

}  // namespace gyrogate::calib
