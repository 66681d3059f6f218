#include "calib/allan/allan_fit.hpp"

#include "base/number_text.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <vector>

namespace gyrogate::calib {
namespace {

constexpr std::size_t Index(AllanTerm term) { return static_cast<std::size_t>(term); }

// d sigma^2 / d (coefficient^2) at tau: the model is linear in the squares.
std::array<double, kAllanTermCount> Basis(double tau_s) {
  return {3.0 / (tau_s * tau_s), 1.0 / tau_s, 2.0 * std::numbers::ln2 / std::numbers::pi,
          tau_s / 3.0, tau_s * tau_s / 2.0};
}

// min ||a x - b|| subject to x >= 0, by the active-set method of Lawson and Hanson (Solving
// Least Squares Problems, 1974, ch. 23). Columns of `a` should be scaled alike.
Eigen::VectorXd NonNegativeLeastSquares(const Eigen::MatrixXd& a, const Eigen::VectorXd& b) {
  const Eigen::Index n = a.cols();
  Eigen::VectorXd x = Eigen::VectorXd::Zero(n);
  std::vector<bool> passive(static_cast<std::size_t>(n), false);
  const double tolerance = 10.0 * std::numeric_limits<double>::epsilon() *
                           a.cwiseAbs().colwise().sum().maxCoeff() *
                           static_cast<double>(std::max(a.rows(), n));
  // Least squares over the passive columns, zero elsewhere.
  auto solve_passive = [&]() {
    std::vector<Eigen::Index> columns;
    for (Eigen::Index j = 0; j < n; ++j) {
      if (passive[static_cast<std::size_t>(j)]) columns.push_back(j);
    }
    Eigen::MatrixXd sub(a.rows(), static_cast<Eigen::Index>(columns.size()));
    for (std::size_t c = 0; c < columns.size(); ++c) {
      sub.col(static_cast<Eigen::Index>(c)) = a.col(columns[c]);
    }
    const Eigen::VectorXd part = sub.colPivHouseholderQr().solve(b);
    Eigen::VectorXd z = Eigen::VectorXd::Zero(n);
    for (std::size_t c = 0; c < columns.size(); ++c) {
      z(columns[c]) = part(static_cast<Eigen::Index>(c));
    }
    return z;
  };

  const int max_iterations = 30 * static_cast<int>(n) + 30;
  int iterations = 0;
  while (iterations < max_iterations) {
    const Eigen::VectorXd gradient = a.transpose() * (b - a * x);
    Eigen::Index entering = -1;
    double largest = tolerance;
    for (Eigen::Index j = 0; j < n; ++j) {
      if (!passive[static_cast<std::size_t>(j)] && gradient(j) > largest) {
        largest = gradient(j);
        entering = j;
      }
    }
    if (entering < 0) break;  // Kuhn-Tucker conditions hold
    passive[static_cast<std::size_t>(entering)] = true;
    while (iterations++ < max_iterations) {
      const Eigen::VectorXd z = solve_passive();
      bool feasible = true;
      double step = 1.0;
      for (Eigen::Index j = 0; j < n; ++j) {
        if (passive[static_cast<std::size_t>(j)] && z(j) <= 0.0) {
          feasible = false;
          step = std::min(step, x(j) / (x(j) - z(j)));
        }
      }
      if (feasible) {
        x = z;
        break;
      }
      x += step * (z - x);
      for (Eigen::Index j = 0; j < n; ++j) {
        if (passive[static_cast<std::size_t>(j)] && x(j) <= tolerance) {
          passive[static_cast<std::size_t>(j)] = false;
          x(j) = 0.0;
        }
      }
    }
  }
  return x;
}

struct UsablePoint {
  double tau_s;
  double avar;
  double adev;
  double weight;  // independent clusters - 1
};

std::vector<UsablePoint> UsablePoints(const AllanCurve& curve, std::size_t min_clusters) {
  std::vector<UsablePoint> points;
  for (const AllanPoint& p : curve.points) {
    const double avar = p.avar_dps2();
    if (p.independent_clusters < min_clusters || !std::isfinite(avar) || !(avar > 0.0) ||
        !(p.tau_s > 0.0)) {
      continue;
    }
    points.push_back(
        {p.tau_s, avar, p.adev_dps, static_cast<double>(p.independent_clusters) - 1.0});
  }
  return points;
}

}  // namespace

double AllanCoefficients::operator[](AllanTerm term) const {
  return const_cast<AllanCoefficients&>(*this)[term];  // one mapping, in the mutable overload
}

double& AllanCoefficients::operator[](AllanTerm term) {
  switch (term) {
    case AllanTerm::kQuantization:
      return q_deg;
    case AllanTerm::kAngleRandomWalk:
      return n_deg_per_sqrt_s;
    case AllanTerm::kBiasInstability:
      return b_dps;
    case AllanTerm::kRateRandomWalk:
      return k_dps_per_sqrt_s;
    case AllanTerm::kRateRamp:
      break;
  }
  return r_dps_per_s;
}

std::optional<double> SlopeMethodCoefficients::operator[](AllanTerm term) const {
  switch (term) {
    case AllanTerm::kQuantization:
      return q_deg;
    case AllanTerm::kAngleRandomWalk:
      return n_deg_per_sqrt_s;
    case AllanTerm::kBiasInstability:
      return b_dps;
    case AllanTerm::kRateRandomWalk:
      return k_dps_per_sqrt_s;
    case AllanTerm::kRateRamp:
      return r_dps_per_s;
  }
  return std::nullopt;
}

double model_allan_variance(const AllanCoefficients& c, double tau_s) {
  const std::array<double, kAllanTermCount> basis = Basis(tau_s);
  double sum = 0.0;
  for (AllanTerm term : kAllanTerms) sum += c[term] * c[term] * basis[Index(term)];
  return sum;
}

namespace {

// One row per term, in AllanTerm order: what the five functions below report.
struct TermInfo {
  std::string_view symbol;
  std::string_view name;
  std::string_view fit_unit;
  std::string_view datasheet_unit;
  double (*to_datasheet)(double);
};
constexpr TermInfo kTermInfo[kAllanTermCount] = {
    {"Q", "quantisation noise", "deg", "arcsec", [](double v) { return arcsec_from_deg(v); }},
    {"N", "angle random walk", "deg/sqrt(s)", "deg/sqrt(h)",
     [](double v) { return deg_per_sqrt_hour_from_deg_per_sqrt_second(v); }},
    {"B", "bias instability", "deg/s", "deg/h",
     [](double v) { return deg_per_hour_from_deg_per_second(v); }},
    {"K", "rate random walk", "deg/s/sqrt(s)", "deg/h/sqrt(h)",
     [](double v) { return deg_per_hour_per_sqrt_hour_from_deg_per_second_per_sqrt_second(v); }},
    {"R", "rate ramp", "deg/s^2", "deg/h^2",
     [](double v) { return deg_per_hour_squared_from_deg_per_second_squared(v); }},
};

}  // namespace

std::string_view term_symbol(AllanTerm term) { return kTermInfo[Index(term)].symbol; }
std::string_view term_name(AllanTerm term) { return kTermInfo[Index(term)].name; }
std::string_view fit_unit(AllanTerm term) { return kTermInfo[Index(term)].fit_unit; }
std::string_view datasheet_unit(AllanTerm term) { return kTermInfo[Index(term)].datasheet_unit; }
double to_datasheet_unit(AllanTerm term, double value_in_fit_unit) {
  return kTermInfo[Index(term)].to_datasheet(value_in_fit_unit);
}

std::string format_coefficient(AllanTerm term, std::optional<double> value_in_fit_unit) {
  std::string line(term_symbol(term));
  line += "  ";
  std::string name(term_name(term));
  name.resize(20, ' ');
  line += name;
  if (!value_in_fit_unit.has_value()) return line + "not found";
  std::string datasheet = format_number("%.4e", to_datasheet_unit(term, *value_in_fit_unit)) + " ";
  datasheet += datasheet_unit(term);
  datasheet.resize(std::max<std::size_t>(datasheet.size(), 26), ' ');
  return line + datasheet + " (" + format_number("%.4e", *value_in_fit_unit) + " " +
         std::string(fit_unit(term)) + ")";
}

std::string format_coefficients(const AllanCoefficients& c) {
  std::string text;
  for (AllanTerm term : kAllanTerms) text += format_coefficient(term, c[term]) + "\n";
  return text;
}

std::string format_coefficients(const SlopeMethodCoefficients& c) {
  std::string text;
  for (AllanTerm term : kAllanTerms) text += format_coefficient(term, c[term]) + "\n";
  return text;
}

Expected<AllanFit> fit_allan_coefficients(const AllanCurve& curve, const AllanFitOptions& options) {
  if (options.min_independent_clusters < 2) {
    return Error{"min_independent_clusters",
                 "is " + std::to_string(options.min_independent_clusters) + "; it must be >= 2"};
  }
  if (options.reweighting_passes < 0) {
    return Error{"reweighting_passes",
                 "is " + std::to_string(options.reweighting_passes) + "; it must be >= 0"};
  }
  std::vector<AllanTerm> terms;
  for (AllanTerm term : kAllanTerms) {
    if (options.fit_term[Index(term)]) terms.push_back(term);
  }
  if (terms.empty()) return Error{"fit_term", "no term to fit: every term is switched off"};
  const std::vector<UsablePoint> points = UsablePoints(curve, options.min_independent_clusters);
  if (points.empty()) {
    return Error{"curve", "no point to fit: of " + std::to_string(curve.points.size()) +
                              " points none has sigma^2 > 0 and at least " +
                              std::to_string(options.min_independent_clusters) +
                              " independent clusters"};
  }

  const auto rows = static_cast<Eigen::Index>(points.size());
  const auto cols = static_cast<Eigen::Index>(terms.size());
  Eigen::MatrixXd basis(rows, cols);
  for (Eigen::Index i = 0; i < rows; ++i) {
    const std::array<double, kAllanTermCount> f = Basis(points[static_cast<std::size_t>(i)].tau_s);
    for (Eigen::Index j = 0; j < cols; ++j)
      basis(i, j) = f[Index(terms[static_cast<std::size_t>(j)])];
  }

  // scale_i: the sigma^2 that residual i is relative to.
  Eigen::VectorXd scale(rows);
  for (Eigen::Index i = 0; i < rows; ++i) scale(i) = points[static_cast<std::size_t>(i)].avar;
  Eigen::VectorXd squares = Eigen::VectorXd::Zero(cols);
  for (int pass = 0; pass <= options.reweighting_passes; ++pass) {
    Eigen::MatrixXd a(rows, cols);
    Eigen::VectorXd b(rows);
    for (Eigen::Index i = 0; i < rows; ++i) {
      const UsablePoint& p = points[static_cast<std::size_t>(i)];
      const double row_weight = std::sqrt(p.weight) / scale(i);
      a.row(i) = basis.row(i) * row_weight;
      b(i) = p.avar * row_weight;
    }
    // Columns to unit length: the basis spans tau^-2 .. tau^2, many decades.
    Eigen::VectorXd column_scale = a.colwise().norm().transpose();
    for (Eigen::Index j = 0; j < cols; ++j) {
      if (!(column_scale(j) > 0.0)) column_scale(j) = 1.0;
      a.col(j) /= column_scale(j);
    }
    squares = NonNegativeLeastSquares(a, b).cwiseQuotient(column_scale);
    const Eigen::VectorXd model = basis * squares;
    for (Eigen::Index i = 0; i < rows; ++i) {
      if (model(i) > 0.0) scale(i) = model(i);
    }
  }

  AllanFit fit;
  fit.points_used = points.size();
  fit.at_zero.fill(true);
  for (std::size_t j = 0; j < terms.size(); ++j) {
    const double square = std::max(0.0, squares(static_cast<Eigen::Index>(j)));
    fit.coefficients[terms[j]] = std::sqrt(square);
    fit.at_zero[Index(terms[j])] = !(square > 0.0);
  }
  double weighted = 0.0, weights = 0.0;
  for (const UsablePoint& p : points) {
    const double model = model_allan_variance(fit.coefficients, p.tau_s);
    const double relative = model > 0.0 ? (model - p.avar) / model : 1.0;
    weighted += p.weight * relative * relative;
    weights += p.weight;
  }
  fit.relative_rms_misfit = std::sqrt(weighted / weights);
  return fit;
}

Expected<SlopeMethodCoefficients> read_slope_method_coefficients(
    const AllanCurve& curve, const SlopeMethodOptions& options) {
  if (!std::isfinite(options.slope_tolerance) || options.slope_tolerance <= 0.0) {
    return Error{"slope_tolerance", "is " + format_number("%.6g", options.slope_tolerance) +
                                        "; it must be finite and > 0"};
  }
  if (options.min_region_points < 2) {
    return Error{"min_region_points",
                 "is " + std::to_string(options.min_region_points) + "; it must be >= 2"};
  }
  const std::vector<UsablePoint> points =
      UsablePoints(curve, std::max<std::size_t>(options.min_independent_clusters, 2));
  if (points.size() < 3) {
    return Error{"curve",
                 "the slope method needs at least 3 points with sigma > 0 and at least " +
                     std::to_string(std::max<std::size_t>(options.min_independent_clusters, 2)) +
                     " independent clusters; the curve has " + std::to_string(points.size())};
  }
  const std::size_t count = points.size();
  std::vector<double> log_tau(count), log_adev(count), slope(count);
  for (std::size_t i = 0; i < count; ++i) {
    log_tau[i] = std::log10(points[i].tau_s);
    log_adev[i] = std::log10(points[i].adev);
  }
  // Local slope: least squares through the point and its neighbours (two points at the ends).
  for (std::size_t i = 0; i < count; ++i) {
    const std::size_t first = i == 0 ? 0 : i - 1;
    const std::size_t last = std::min(count - 1, i + 1);
    double mean_x = 0.0, mean_y = 0.0;
    for (std::size_t j = first; j <= last; ++j) {
      mean_x += log_tau[j];
      mean_y += log_adev[j];
    }
    const double m = static_cast<double>(last - first + 1);
    mean_x /= m;
    mean_y /= m;
    double sxy = 0.0, sxx = 0.0;
    for (std::size_t j = first; j <= last; ++j) {
      sxy += (log_tau[j] - mean_x) * (log_adev[j] - mean_y);
      sxx += (log_tau[j] - mean_x) * (log_tau[j] - mean_x);
    }
    slope[i] = sxy / sxx;
  }

  // The value at tau_read of the line of slope `target` through the longest region of that
  // slope, or nothing.
  auto read_line = [&](double target, double tau_read) -> std::optional<double> {
    std::size_t best_begin = 0, best_length = 0;
    for (std::size_t i = 0; i < count;) {
      if (std::abs(slope[i] - target) > options.slope_tolerance) {
        ++i;
        continue;
      }
      std::size_t j = i;
      while (j < count && std::abs(slope[j] - target) <= options.slope_tolerance) ++j;
      if (j - i > best_length) {
        best_begin = i;
        best_length = j - i;
      }
      i = j;
    }
    if (best_length < options.min_region_points) return std::nullopt;
    double weighted = 0.0, weights = 0.0;
    for (std::size_t i = best_begin; i < best_begin + best_length; ++i) {
      weighted += points[i].weight * (log_adev[i] - target * log_tau[i]);
      weights += points[i].weight;
    }
    const double intercept = weighted / weights;
    return std::pow(10.0, intercept + target * std::log10(tau_read));
  };

  SlopeMethodCoefficients result;
  // sigma = sqrt(3) Q / tau is Q at tau = sqrt(3); N / sqrt(tau) is N at 1; K sqrt(tau / 3) is K
  // at 3; R tau / sqrt(2) is R at sqrt(2).
  result.q_deg = read_line(-1.0, std::sqrt(3.0));
  result.n_deg_per_sqrt_s = read_line(-0.5, 1.0);
  result.k_dps_per_sqrt_s = read_line(0.5, 3.0);
  result.r_dps_per_s = read_line(1.0, std::sqrt(2.0));
  const auto lowest =
      std::min_element(points.begin(), points.end(),
                       [](const UsablePoint& p, const UsablePoint& q) { return p.adev < q.adev; });
  if (lowest != points.begin() && lowest != points.end() - 1) {
    result.b_dps = lowest->adev / kBiasInstabilityFactor;
  }
  return result;
}

}  // namespace gyrogate::calib
