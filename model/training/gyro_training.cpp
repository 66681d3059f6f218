#include "model/training/gyro_training.hpp"

#include <algorithm>
#include <cmath>
#include <memory>
#include <sstream>
#include <vector>

#include <Eigen/Dense>

#include "base/axes.hpp"
#include "model/gyro_compensator.hpp"
#include "model/training/elm_training.hpp"
#include "model/training/stage_inverse.hpp"

namespace gyrogate::model::training {

namespace {

using Row = std::array<double, LinearStage::kMaxAxes>;

constexpr std::size_t kMinResidualRows = 200;
constexpr std::size_t kSteadySamples = 16;
constexpr std::size_t kMinSteadyRows = 1000;

ElmSearchOptions make_default_search() {
  ElmSearchOptions o;  // the paper's box, improved activation, hold-out fitness
  o.pso.swarm_size = 20;
  o.pso.iterations = 30;
  return o;
}

// A series with its rows clamped and checked.
struct Checked {
  const GyroSeries* s = nullptr;
  std::size_t length = 0, begin = 0, end = 0;
};

Expected<std::vector<Checked>> check_series(std::span<const GyroSeries> series, int n,
                                            bool* has_temp, bool* has_acc) {
  std::vector<Checked> out;
  for (std::size_t k = 0; k < series.size(); ++k) {
    const GyroSeries& s = series[k];
    const std::string at = "series " + std::to_string(k);
    Checked c{&s, s.raw_dps[0].size(), 0, 0};
    for (int a = 0; a < n; ++a) {
      if (s.raw_dps[a].size() != c.length || s.reference_dps[a].size() != c.length) {
        return Error{at, "every axis needs raw and reference rates of the same length"};
      }
    }
    if (!s.temp_degC.empty() && s.temp_degC.size() != c.length) {
      return Error{at, "has " + std::to_string(s.temp_degC.size()) + " temperatures for " +
                           std::to_string(c.length) + " samples"};
    }
    if (k == 0) *has_temp = !s.temp_degC.empty();
    if (*has_temp != !s.temp_degC.empty()) {
      return Error{at, "has no temperature where series 0 has one, or the other way round"};
    }
    const bool acc = !s.acc_g[0].empty() || !s.acc_g[1].empty() || !s.acc_g[2].empty();
    for (int a = 0; acc && a < 3; ++a) {
      if (s.acc_g[a].size() != c.length) {
        return Error{at, "has " + std::to_string(s.acc_g[a].size()) + " accelerations on axis " +
                             std::to_string(a) + " for " + std::to_string(c.length) + " samples"};
      }
    }
    if (k == 0) *has_acc = acc;
    if (*has_acc != acc) {
      return Error{at, "has no accelerations where series 0 has them, or the other way round"};
    }
    c.end = std::min(s.end, c.length);
    c.begin = std::min(s.begin, c.end);
    for (std::size_t r = 0; r < c.end; ++r) {
      for (int a = 0; a < n; ++a) {
        if (!std::isfinite(s.raw_dps[a][r]) || !std::isfinite(s.reference_dps[a][r])) {
          return Error{at + " row " + std::to_string(r), "has a non-finite rate"};
        }
      }
      if (*has_temp && !std::isfinite(s.temp_degC[r])) {
        return Error{at + " row " + std::to_string(r), "has a non-finite temperature"};
      }
      for (int a = 0; acc && a < 3; ++a) {
        if (!std::isfinite(s.acc_g[a][r])) {
          return Error{at + " row " + std::to_string(r), "has a non-finite acceleration"};
        }
      }
    }
    if (c.end > c.begin) out.push_back(c);
  }
  if (out.empty()) return Error{"series", "no training row"};
  return out;
}

// One training row: index in the checked series and row in that series.
struct RowRef {
  std::size_t series = 0, row = 0;
};

// Every stride-th of the `used` training rows in order (all of them, or with `steady` the steady
// ones only), stride the smallest that leaves at most max_rows: an even subsample.
std::vector<RowRef> even_subsample(const std::vector<Checked>& cs,
                                   const std::vector<std::vector<bool>>* steady, std::size_t used,
                                   std::size_t max_rows) {
  const std::size_t stride = (used + max_rows - 1) / max_rows;
  std::vector<RowRef> out;
  out.reserve((used + stride - 1) / stride);
  std::size_t g = 0;
  for (std::size_t si = 0; si < cs.size(); ++si) {
    for (std::size_t r = cs[si].begin; r < cs[si].end; ++r) {
      if (steady != nullptr && !(*steady)[si][r]) continue;
      if (g++ % stride == 0) out.push_back({si, r});
    }
  }
  return out;
}

Row raw_row(const GyroSeries& s, std::size_t r, int n) {
  Row v{};
  for (int a = 0; a < n; ++a) v[a] = s.raw_dps[a][r];
  return v;
}

double temp_at(const GyroSeries& s, std::size_t r) {
  return s.temp_degC.empty() ? 0.0 : s.temp_degC[r];
}

// The fewest distinct reference rates any axis shows over the training rows, counted up to 3.
int fewest_reference_levels(const std::vector<Checked>& cs, int n) {
  int fewest = 3;
  for (int a = 0; a < n; ++a) {
    std::vector<double> seen;
    for (const Checked& c : cs) {
      for (std::size_t r = c.begin; r < c.end && seen.size() < 3; ++r) {
        const double v = c.s->reference_dps[a][r];
        const bool known = std::any_of(seen.begin(), seen.end(), [v](double w) {
          return std::abs(v - w) <= 1e-9 * std::max(1.0, std::abs(w));
        });
        if (!known) seen.push_back(v);
      }
    }
    fewest = std::min(fewest, static_cast<int>(seen.size()));
  }
  return fewest;
}

bool constant_reference(const Checked& c, int n) {
  for (int a = 0; a < n; ++a) {
    const auto ref = c.s->reference_dps[a].subspan(c.begin, c.end - c.begin);
    const auto [lo, hi] = std::minmax_element(ref.begin(), ref.end());
    if (*hi - *lo > 1e-9 * std::max(1.0, std::abs(*hi))) return false;
  }
  return true;
}

// The candidate inputs of a residual, as groups: g < n axis g's raw rate (taps columns), then
// kTemperature, kTemperatureRate and kAcceleration + a (a in [0, 3)), each offered or not. The
// columns of the matrix of every offered input are in ResidualInputs' order: the rates, the
// temperature rate, the accelerations offered, the temperature.
struct Candidates {
  int axes = 0, taps = 1;
  bool temperature = false, temperature_rate = false;
  std::array<bool, 3> acceleration{};

  [[nodiscard]] int temperature_group() const { return axes; }
  [[nodiscard]] int rate_group() const { return axes + 1; }
  [[nodiscard]] int acceleration_group(int a) const { return axes + 2 + a; }
  [[nodiscard]] int groups() const { return axes + 5; }
  [[nodiscard]] bool offered(int g) const {
    if (g < axes) return true;
    if (g == temperature_group()) return temperature;
    if (g == rate_group()) return temperature_rate;
    return acceleration[static_cast<std::size_t>(g - axes - 2)];
  }
  [[nodiscard]] std::string name(int g) const {
    if (g < axes) return std::string(axis_name(static_cast<std::size_t>(g)));
    if (g == temperature_group()) return "T";
    if (g == rate_group()) return "dT/dt";
    return "acc_" + std::string(axis_name(static_cast<std::size_t>(g - axes - 2)));
  }
  [[nodiscard]] std::vector<bool> all() const {
    std::vector<bool> chosen(static_cast<std::size_t>(groups()));
    for (int g = 0; g < groups(); ++g) chosen[static_cast<std::size_t>(g)] = offered(g);
    return chosen;
  }
  [[nodiscard]] ResidualInputs inputs(const std::vector<bool>& chosen) const {
    ResidualInputs in;
    in.rate_taps = {0, 0, 0};
    for (int a = 0; a < axes; ++a) in.rate_taps[a] = chosen[a] ? taps : 0;
    in.temperature = temperature && chosen[temperature_group()];
    in.temperature_rate = temperature_rate && chosen[rate_group()];
    for (int a = 0; a < 3; ++a) {
      in.acceleration[a] = acceleration[a] && chosen[acceleration_group(a)];
    }
    return in;
  }
  // The columns of `all` (every offered group) that `chosen` takes, in ResidualInputs' order,
  // each with its group among the chosen (axis a's taps one group, each other input one of its
  // own, numbered 0, 1, ...: ElmSpec::input_group).
  struct Taken {
    Eigen::Index column = 0;
    int group = 0;
  };
  [[nodiscard]] std::vector<Taken> taken(const std::vector<bool>& chosen) const {
    std::vector<Taken> out;
    int g = 0;
    const auto take = [&](Eigen::Index first, int count, bool is_chosen) {
      if (!is_chosen) return;
      for (int k = 0; k < count; ++k) out.push_back({first + k, g});
      ++g;
    };
    for (int a = 0; a < axes; ++a) take(a * taps, taps, chosen[a]);
    Eigen::Index next = axes * taps;  // the offered inputs after the rates, in `all`
    if (temperature_rate) take(next++, 1, chosen[rate_group()]);
    for (int a = 0; a < 3; ++a) {
      if (acceleration[a]) take(next++, 1, chosen[acceleration_group(a)]);
    }
    if (temperature) take(next, 1, chosen[temperature_group()]);
    return out;
  }
  [[nodiscard]] std::vector<int> column_groups(const std::vector<bool>& chosen) const {
    std::vector<int> out;
    for (const Taken& t : taken(chosen)) out.push_back(t.group);
    return out;
  }
  [[nodiscard]] Eigen::MatrixXd columns(const Eigen::MatrixXd& all,
                                        const std::vector<bool>& chosen) const {
    const std::vector<Taken> cols = taken(chosen);
    Eigen::MatrixXd out(all.rows(), static_cast<Eigen::Index>(cols.size()));
    for (std::size_t j = 0; j < cols.size(); ++j)
      out.col(static_cast<Eigen::Index>(j)) = all.col(cols[j].column);
    return out;
  }
};

// The sample context of row r of a series: its temperature, the temperature rate estimated from
// the series' start (rates[r]) and its accelerations.
SensorContext context_at(const GyroSeries& s, std::size_t r, const std::vector<double>& rates) {
  SensorContext c;
  c.temp_degC = s.temp_degC.empty() ? 0.0 : s.temp_degC[r];
  c.temp_rate_degC_per_min = rates.empty() ? 0.0 : rates[r];
  c.has_acc = !s.acc_g[0].empty();
  if (c.has_acc) {
    for (int a = 0; a < 3; ++a) c.acc_g[static_cast<std::size_t>(a)] = s.acc_g[a][r];
  }
  return c;
}

// The squared error of `stage` on sample r of `ls`, summed over its axes (its accelerations'
// term when `ls` has them).
double stage_square_error(const LinearStage& stage, const LinearSamples& ls, Eigen::Index r) {
  const Eigen::Index axes = ls.raw_dps.cols();
  Row raw{};
  for (Eigen::Index a = 0; a < axes; ++a) raw[a] = ls.raw_dps(r, a);
  Row out = stage.evaluate(raw, ls.temp_degC(r));
  if (ls.acc_g.rows() == ls.raw_dps.rows()) {
    stage.add_acceleration(std::array<double, 3>{ls.acc_g(r, 0), ls.acc_g(r, 1), ls.acc_g(r, 2)},
                           out);
  }
  double sq = 0.0;
  for (Eigen::Index a = 0; a < axes; ++a) sq += std::pow(out[a] - ls.reference_dps(r, a), 2);
  return sq;
}

// Mean squared error (over samples and axes) of the closed-form linear stage under `lo` over
// `blocks` folds of contiguous rows, each fold predicted by a stage fitted on the others;
// infinity when a fold cannot be fitted.
double stage_validation_mse(const LinearSamples& ls, LinearFitOptions lo, int blocks) {
  const Eigen::Index n = ls.raw_dps.rows();
  const Eigen::Index axes = ls.raw_dps.cols();
  lo.reference_temp_degC = ls.temp_degC.mean();
  double sq = 0.0;
  for (int b = 0; b < blocks; ++b) {
    const Eigen::Index lo_row = n * b / blocks, hi_row = n * (b + 1) / blocks;
    const Eigen::Index keep = n - (hi_row - lo_row);
    LinearSamples fit;
    fit.raw_dps.resize(keep, axes);
    fit.reference_dps.resize(keep, axes);
    fit.temp_degC.resize(keep);
    fit.raw_dps << ls.raw_dps.topRows(lo_row), ls.raw_dps.bottomRows(n - hi_row);
    fit.reference_dps << ls.reference_dps.topRows(lo_row), ls.reference_dps.bottomRows(n - hi_row);
    fit.temp_degC << ls.temp_degC.head(lo_row), ls.temp_degC.tail(n - hi_row);
    if (ls.acc_g.rows() == n) {
      fit.acc_g.resize(keep, 3);
      fit.acc_g << ls.acc_g.topRows(lo_row), ls.acc_g.bottomRows(n - hi_row);
    }
    auto stage = fit_linear_stage_closed_form(fit, lo);
    if (!stage) return std::numeric_limits<double>::infinity();
    for (Eigen::Index r = lo_row; r < hi_row; ++r) {
      sq += stage_square_error(stage.value(), ls, r);
    }
  }
  return sq / static_cast<double>(n * axes);
}

// Mean squared error (over samples and axes) of the closed-form linear stage under `lo` fitted on
// every sample of `ls`, on them (infinity when it cannot be fitted).
double stage_fit_mse(const LinearSamples& ls, LinearFitOptions lo) {
  lo.reference_temp_degC = ls.temp_degC.mean();
  auto stage = fit_linear_stage_closed_form(ls, lo);
  if (!stage) return std::numeric_limits<double>::infinity();
  double sq = 0.0;
  for (Eigen::Index r = 0; r < ls.raw_dps.rows(); ++r)
    sq += stage_square_error(stage.value(), ls, r);
  return sq / static_cast<double>(ls.raw_dps.rows() * ls.raw_dps.cols());
}

// Mean squared error of `spec` over `blocks` folds of contiguous rows: each fold scored by a
// network trained on the other rows. As in the gateway, where the trained envelope keeps a
// network from extrapolating, a row of the fold with an input outside the range the other rows
// cover (widened by kBlockedMarginFraction of its width) is scored as the linear stage alone
// (target 0 predicted): a calibration run visits its conditions in turn (a tilt table, a
// centrifuge, a warm-up), so a fold often holds one no other fold has, and the network must not
// be judged on what it would never be asked.
constexpr double kBlockedMarginFraction = 0.05;

Expected<double> blocked_validation_mse(const Dataset& d, const InputLayout& layout,
                                        const ElmSpec& spec, int blocks) {
  const Eigen::Index n = d.size();
  double sq = 0.0;
  for (int b = 0; b < blocks; ++b) {
    const Eigen::Index lo = n * b / blocks, hi = n * (b + 1) / blocks;
    Dataset fit;
    fit.inputs.resize(n - (hi - lo), d.inputs.cols());
    fit.targets.resize(n - (hi - lo));
    fit.inputs.topRows(lo) = d.inputs.topRows(lo);
    fit.inputs.bottomRows(n - hi) = d.inputs.bottomRows(n - hi);
    fit.targets.head(lo) = d.targets.head(lo);
    fit.targets.tail(n - hi) = d.targets.tail(n - hi);
    auto elm = train_elm(fit, layout, spec);
    if (!elm) return elm.error();
    Eigen::VectorXd predicted = elm.value().predict(d.inputs.middleRows(lo, hi - lo));
    const Eigen::RowVectorXd seen_lo = fit.inputs.colwise().minCoeff();
    const Eigen::RowVectorXd seen_hi = fit.inputs.colwise().maxCoeff();
    const Eigen::RowVectorXd margin = kBlockedMarginFraction * (seen_hi - seen_lo);
    for (Eigen::Index r = lo; r < hi; ++r) {
      const auto row = d.inputs.row(r);
      const bool inside = ((row.array() >= (seen_lo - margin).array()) &&
                           (row.array() <= (seen_hi + margin).array()))
                              .all();
      if (!inside) predicted(r - lo) = 0.0;
    }
    sq += (predicted - d.targets.segment(lo, hi - lo)).squaredNorm();
  }
  return sq / static_cast<double>(n);
}

// The checked series and the temperature rate of their rows: what every step reads.
struct TrainingRows {
  std::vector<Checked> series;
  bool has_temp = false, has_acc = false;
  // temp_rates[si][r]: row r's temperature rate, estimated from the series' first row on as a
  // GyroCompensator does from the start of a stream (empty without temperature).
  std::vector<std::vector<double>> temp_rates;
};

Expected<TrainingRows> training_rows(std::span<const GyroSeries> series, int n,
                                     const TemperatureRateFilter& rate_filter) {
  TrainingRows t;
  auto checked = check_series(series, n, &t.has_temp, &t.has_acc);
  if (!checked) return checked.error();
  t.series = std::move(checked).value();
  t.temp_rates.resize(t.series.size());
  if (t.has_temp) {
    for (std::size_t si = 0; si < t.series.size(); ++si) {
      TemperatureRateEstimator estimator(rate_filter);
      t.temp_rates[si].resize(t.series[si].end);
      for (std::size_t r = 0; r < t.series[si].end; ++r) {
        t.temp_rates[si][r] = estimator.update(t.series[si].s->temp_degC[r]);
      }
    }
  }
  return t;
}

// 2. What the training rows cover: the trained envelope (computed first: step 1 uses its
// ranges), the temperatures' span and whether every series' reference is constant (step 4).
struct Coverage {
  TrainedEnvelope envelope;
  std::size_t rows = 0;  // training rows
  double t_lo = 0.0, t_hi = 0.0;
  bool constant_rates = true;
};

Coverage training_coverage(const TrainingRows& t, int n) {
  Coverage cov;
  cov.envelope.axes = n;
  cov.envelope.has_temperature = t.has_temp;
  for (std::size_t si = 0; si < t.series.size(); ++si) {
    const Checked& c = t.series[si];
    for (std::size_t r = c.begin; r < c.end; ++r, ++cov.rows) {
      const Row raw = raw_row(*c.s, r, n);
      const SensorContext ctx = context_at(*c.s, r, t.temp_rates[si]);
      const double temp = ctx.temp_degC;
      if (cov.rows == 0) {
        cov.envelope.start(raw, ctx);
        cov.t_lo = cov.t_hi = temp;
      } else {
        cov.envelope.extend(raw, ctx);
        cov.t_lo = std::min(cov.t_lo, temp);
        cov.t_hi = std::max(cov.t_hi, temp);
      }
    }
    cov.constant_rates = cov.constant_rates && constant_reference(c, n);
  }
  return cov;
}

// Steady rows: the reference has changed by at most max_step_dps per sample on every axis over
// the last kSteadySamples samples (the sensor's lag has settled).
struct SteadyRows {
  std::vector<std::vector<bool>> steady;  // [series][row], every row up to the series' end
  std::size_t count = 0;                  // steady training rows
};

SteadyRows steady_rows(const std::vector<Checked>& cs, int n, double max_step_dps) {
  SteadyRows out;
  out.steady.resize(cs.size());
  for (std::size_t si = 0; si < cs.size(); ++si) {
    const Checked& c = cs[si];
    out.steady[si].assign(c.end, false);
    std::size_t run = 0;
    for (std::size_t r = 0; r < c.end; ++r) {
      bool small = r > 0;
      for (int a = 0; a < n && small; ++a) {
        small = std::abs(c.s->reference_dps[a][r] - c.s->reference_dps[a][r - 1]) <= max_step_dps;
      }
      run = small ? run + 1 : 0;
      out.steady[si][r] = run >= kSteadySamples;
      if (r >= c.begin && out.steady[si][r]) ++out.count;
    }
  }
  return out;
}

// The picked rows as the linear stage's fitting samples.
// The picked rows as the linear stage's fitting samples (with their accelerations when the
// series have them).
LinearSamples linear_samples(const std::vector<Checked>& cs, const std::vector<RowRef>& picked,
                             int n, bool has_acc) {
  const auto count = static_cast<Eigen::Index>(picked.size());
  LinearSamples ls;
  ls.raw_dps.resize(count, n);
  ls.reference_dps.resize(count, n);
  ls.temp_degC.resize(count);
  if (has_acc) ls.acc_g.resize(count, 3);
  for (Eigen::Index k = 0; k < count; ++k) {
    const auto [si, r] = picked[static_cast<std::size_t>(k)];
    const GyroSeries& s = *cs[si].s;
    for (int a = 0; a < n; ++a) {
      ls.raw_dps(k, a) = s.raw_dps[a][r];
      ls.reference_dps(k, a) = s.reference_dps[a][r];
    }
    ls.temp_degC(k) = temp_at(s, r);
    if (has_acc) {
      for (int j = 0; j < 3; ++j) ls.acc_g(k, j) = s.acc_g[j][r];
    }
  }
  return ls;
}

// Whether the references of the n axes and a constant are linearly independent.
bool references_separate_axes(const Eigen::MatrixXd& reference_dps) {
  const Eigen::Index n = reference_dps.cols();
  Eigen::MatrixXd design(reference_dps.rows(), n + 1);
  design.leftCols(n) = reference_dps;
  design.col(n).setOnes();
  return Eigen::ColPivHouseholderQR<Eigen::MatrixXd>(design).rank() == n + 1;
}

// The grid {lo, middle, hi}^n of the raw ranges seen: where the stage will be used.
Eigen::MatrixXd rate_grid(const TrainedEnvelope& envelope, int n) {
  Eigen::MatrixXd corners(static_cast<Eigen::Index>(std::pow(3, n)), n);
  for (Eigen::Index k = 0; k < corners.rows(); ++k) {
    Eigen::Index code = k;
    for (int a = 0; a < n; ++a, code /= 3) {
      const SeenRange& r = envelope.rate_range_dps[a];
      corners(k, a) = code % 3 == 0 ? r.lo : code % 3 == 1 ? 0.5 * (r.lo + r.hi) : r.hi;
    }
  }
  return corners;
}

// A structure of the linear stage the data allow, with its blocked validation MSE and its
// leverage over the rate grid.
struct Structure {
  bool cross_axis, quadratic;
  double mse, leverage;
};

// The structures lo allows (K diagonal or full, with or without the quadratic; full only when
// the references separate the axes), simplest first.
std::vector<Structure> structure_candidates(const LinearSamples& ls, const LinearFitOptions& lo,
                                            bool separable, const Eigen::MatrixXd& corners,
                                            int blocks) {
  std::vector<Structure> candidates;
  for (const bool cross : {false, true}) {
    for (const bool quad : {false, true}) {
      if ((cross && !(lo.cross_axis && separable)) || (quad && !lo.quadratic)) continue;
      if (!lo.scale && cross) continue;
      LinearFitOptions c = lo;
      c.cross_axis = cross;
      c.quadratic = quad;
      auto leverage = linear_stage_leverage(ls, c, corners);
      candidates.push_back({cross, quad, stage_validation_mse(ls, c, blocks),
                            leverage ? leverage.value() : std::numeric_limits<double>::infinity()});
    }
  }
  return candidates;
}

// Among the candidates determined well enough over the ranges seen (the output's variance at
// every corner at most max_leverage times the noise's), the simplest whose blocked validation is
// within 0.5 % of the best: rates that barely separate the axes (or barely bend) must not buy
// coefficients that only fit this run. When none is determined, the one of the smallest
// leverage; nullptr without candidates.
const Structure* choose_structure(const std::vector<Structure>& candidates, double max_leverage) {
  const Structure* chosen = nullptr;
  for (const Structure& c : candidates) {
    if (chosen == nullptr || c.leverage < chosen->leverage) chosen = &c;
  }
  double best = std::numeric_limits<double>::infinity();
  for (const Structure& c : candidates) {
    if (c.leverage <= max_leverage) best = std::min(best, c.mse);
  }
  for (const Structure& c : candidates) {
    if (c.leverage <= max_leverage && c.mse <= best * 1.005) return &c;
  }
  return chosen;
}

// K(T): tried on lo's structure when the temperatures vary (or asked for), kept
// (lo.scale_temperature) when the data determine it where the stage will be used (the leverage
// over the grid at the lowest and the highest training temperature at most max_leverage) and it
// lowers the blocked validation MSE by more than 0.5 %. Returns the note ("" when not tried).
std::string try_scale_temperature(const LinearSamples& ls, LinearFitOptions& lo,
                                  const Eigen::MatrixXd& corners, const Coverage& cov,
                                  bool temperature_varies, const GyroTrainOptions& o) {
  if (!lo.scale || !o.scale_temperature.value_or(temperature_varies)) return "";
  const int n = static_cast<int>(corners.cols());
  LinearFitOptions with = lo;
  with.scale_temperature = true;
  const double mse_without = stage_validation_mse(ls, lo, o.validation_blocks);
  const double mse_with = stage_validation_mse(ls, with, o.validation_blocks);
  Eigen::MatrixXd hot_and_cold(2 * corners.rows(), n);
  hot_and_cold << corners, corners;
  Eigen::VectorXd temps(2 * corners.rows());
  temps << Eigen::VectorXd::Constant(corners.rows(), cov.t_lo),
      Eigen::VectorXd::Constant(corners.rows(), cov.t_hi);
  auto leverage = linear_stage_leverage(ls, with, hot_and_cold, &temps);
  const double lev = leverage ? leverage.value() : std::numeric_limits<double>::infinity();
  lo.scale_temperature =
      o.scale_temperature.has_value() || (lev <= o.max_leverage && mse_with * 1.005 < mse_without);
  std::ostringstream note;
  note << "; K(T) " << (lo.scale_temperature ? "fitted" : "left out") << " (blocked validation MSE "
       << mse_with << " with it, " << mse_without << " without; leverage " << lev << ")";
  return note.str();
}

// The accelerometer axes whose accelerations span min_acc_span_g over the training rows (none
// without accelerations): what H and the residuals may take.
std::array<bool, 3> spanned_acceleration_axes(const Coverage& cov, bool has_acc,
                                              const GyroTrainOptions& o) {
  std::array<bool, 3> spanned{};
  for (std::size_t j = 0; j < 3; ++j) {
    const SeenRange& r = cov.envelope.acc_range_g[j];
    spanned[j] = has_acc && r.hi - r.lo >= o.min_acc_span_g;
  }
  return spanned;
}

// H: fitted (lo.acceleration) on the accelerometer axes that span min_acc_span_g when every fold
// of the blocked validation determines it and, fitted on all the rows, it lowers their MSE by
// more than 0.5 % (nine parameters fitted to noise alone lower it by about 9 / rows; a gyro whose
// g-sensitivity is below its noise, as the STIM300's, is better without), or when asked for.
// Not judged by that validation as K(T) is: a calibration run visits its accelerations one
// condition at a time (the tilt table at rest, the centrifuge, where the centripetal force goes
// with the rate squared and so with q, the shaker), and a fold that holds the tilt table leaves H
// confounded with q in the others. On the mpu6000 (calibration seed 3) that validation was 1 %
// worse with H, while H took the linear stage's x on the held-out tilt and centrifuge from 1.44
// and 1.40 times the causal floor to 1.20 and 1.05, and y all at once from 1.53 to 1.29
// (docs/model.md). Returns the note ("" when not tried).
std::string try_acceleration_sensitivity(const LinearSamples& ls, LinearFitOptions& lo,
                                         const Coverage& cov, bool has_acc,
                                         const GyroTrainOptions& o) {
  const std::array<bool, 3> spanned = spanned_acceleration_axes(cov, has_acc, o);
  std::string on;
  for (std::size_t j = 0; j < 3; ++j) {
    if (spanned[j]) on += " acc_" + std::string(axis_name(j));
  }
  if (on.empty() || !o.acceleration_sensitivity.value_or(true)) return "";
  LinearFitOptions with = lo;
  with.acceleration = spanned;
  const double mse_without = stage_validation_mse(ls, lo, o.validation_blocks);
  const double mse_with = stage_validation_mse(ls, with, o.validation_blocks);
  const double fit_without = stage_fit_mse(ls, lo), fit_with = stage_fit_mse(ls, with);
  const bool keep = o.acceleration_sensitivity.has_value() ||
                    (std::isfinite(mse_with) && fit_with < (1.0 - 0.005) * fit_without);
  if (keep) lo.acceleration = spanned;
  std::ostringstream note;
  note << "; acceleration sensitivity on" << on << (keep ? " fitted" : " left out")
       << " (training MSE " << fit_with << " with it, " << fit_without
       << " without; blocked validation MSE " << mse_with << " with it, " << mse_without
       << " without)";
  return note.str();
}

// What the notes say of the linear stage's structure and the candidates'.
std::string structure_note(const LinearFitOptions& lo, bool separable,
                           const std::vector<Structure>& candidates,
                           const std::string& scale_temperature_note) {
  std::ostringstream st;
  st << (!lo.scale ? "bias only (one reference rate per axis)"
         : !lo.cross_axis
             ? (separable ? "K diagonal"
                          : "K diagonal (the reference rates do not separate the axes)")
             : "K full")
     << (lo.quadratic ? " with quadratic" : "") << " (blocked validation MSE:";
  for (const Structure& c : candidates) {
    st << (&c == candidates.data() ? " " : ", ") << (c.cross_axis ? "full" : "diagonal")
       << (c.quadratic ? "+q " : " ") << c.mse << " (leverage " << c.leverage << ")";
  }
  st << ")" << scale_temperature_note;
  return st.str();
}

struct LinearStep {
  LinearFitResult fit;
  std::string structure;  // for the notes
};

// 1. The linear stage on evenly subsampled rows (the steady ones when there are enough).
Expected<LinearStep> fit_linear_step(const TrainingRows& t, const Coverage& cov,
                                     const SteadyRows& steady, bool temperature_varies,
                                     const GyroTrainOptions& o) {
  const int n = o.axes;
  const std::vector<Checked>& cs = t.series;
  const bool steady_only = steady.count >= kMinSteadyRows;
  const LinearSamples ls =
      linear_samples(cs,
                     even_subsample(cs, steady_only ? &steady.steady : nullptr,
                                    steady_only ? steady.count : cov.rows, o.max_linear_samples),
                     n, t.has_acc);
  LinearFitOptions lo = o.linear;
  lo.bias_degree = o.bias_degree ? *o.bias_degree : (temperature_varies ? 1 : 0);
  lo.scale_temperature = false;  // the structure is chosen without K(T), then K(T) is tried
  lo.acceleration = {};          // and then H
  // As much structure as the reference rates determine (see the header).
  const int levels = fewest_reference_levels(cs, n);
  lo.scale = lo.scale && levels >= 2;
  lo.quadratic = lo.quadratic && levels >= 3;
  const bool separable = references_separate_axes(ls.reference_dps);
  const Eigen::MatrixXd corners = rate_grid(cov.envelope, n);
  const std::vector<Structure> candidates =
      structure_candidates(ls, lo, separable, corners, o.validation_blocks);
  if (const Structure* chosen = choose_structure(candidates, o.max_leverage)) {
    lo.cross_axis = chosen->cross_axis;
    lo.quadratic = chosen->quadratic;
  }
  // In this order: H is tried on the structure with K(T) decided.
  std::string scale_temperature =
      try_scale_temperature(ls, lo, corners, cov, temperature_varies, o);
  scale_temperature += try_acceleration_sensitivity(ls, lo, cov, t.has_acc, o);
  LinearStep step;
  step.structure = structure_note(lo, separable, candidates, scale_temperature);
  auto fit = fit_linear_stage(ls, lo);
  if (!fit) return Error{"linear stage: " + fit.error().where, fit.error().what};
  step.fit = std::move(fit).value();
  return step;
}

// 1b. The lead filter, on every training row, against the raw rate the stage's inverse gives for
// the reference; nullopt when not fitted (one tap, constant rates only: nothing to learn there;
// too few rows to validate it).
Expected<std::optional<LeadFitResult>> fit_lead_step(const TrainingRows& t, const Coverage& cov,
                                                     const LinearStage& stage,
                                                     const GyroTrainOptions& o) {
  const int n = o.axes;
  LeadFitOptions lead_options;
  lead_options.axes = n;
  lead_options.taps = o.lead_taps;
  lead_options.validation_blocks = o.validation_blocks;
  lead_options.min_gain = o.min_residual_gain;
  lead_options.sample_rate_hz = o.sample_rate_hz;
  lead_options.max_noise_gain = o.lead_max_noise_gain;
  lead_options.contracts = o.lead_contracts;
  if (o.lead_taps <= 1 || cov.constant_rates || cov.rows < lead_fit_min_rows(lead_options)) {
    return std::optional<LeadFitResult>();
  }
  // desired = u with K (u - b(T)) + q u^2 = reference (model/training/stage_inverse.hpp).
  const StageInverse inverse(stage);
  const std::vector<Checked>& cs = t.series;
  std::vector<std::array<std::vector<double>, LinearStage::kMaxAxes>> desired(cs.size());
  std::vector<LeadFitSeries> lead_series;
  for (std::size_t si = 0; si < cs.size(); ++si) {
    const Checked& c = cs[si];
    for (int a = 0; a < n; ++a) desired[si][a].resize(c.end);
    std::array<double, LinearStage::kMaxAxes> ref{};
    const bool acc_term = stage.uses_acceleration() && !c.s->acc_g[0].empty();
    for (std::size_t r = 0; r < c.end; ++r) {
      for (int a = 0; a < n; ++a) ref[static_cast<std::size_t>(a)] = c.s->reference_dps[a][r];
      if (acc_term) {  // the stage's output without H's term is what u must give
        std::array<double, LinearStage::kMaxAxes> h{};
        const std::array<double, 3> acc{c.s->acc_g[0][r], c.s->acc_g[1][r], c.s->acc_g[2][r]};
        stage.add_acceleration(acc, h);
        for (int a = 0; a < n; ++a)
          ref[static_cast<std::size_t>(a)] -= h[static_cast<std::size_t>(a)];
      }
      const auto u = inverse(ref, temp_at(*c.s, r));
      for (int a = 0; a < n; ++a) desired[si][a][r] = u[static_cast<std::size_t>(a)];
    }
    LeadFitSeries ls;
    for (int a = 0; a < n; ++a) {
      ls.raw_dps[a] = c.s->raw_dps[a].first(c.end);
      ls.desired_dps[a] = desired[si][a];
    }
    ls.begin = c.begin;
    ls.end = c.end;
    lead_series.push_back(ls);
  }
  auto lead = fit_lead_filter(lead_series, lead_options);
  if (!lead) return Error{"lead filter: " + lead.error().where, lead.error().what};
  return std::optional<LeadFitResult>(std::move(lead).value());
}

// 3. The residuals' candidate inputs: every axis' rate, the temperature and its rate when the
// temperatures vary, each acceleration axis that spans min_acc_span_g.
Candidates residual_candidates(const Coverage& cov, bool has_acc, bool temperature_varies,
                               const GyroTrainOptions& o) {
  Candidates cand{o.axes, o.rate_taps, temperature_varies,
                  temperature_varies && o.temperature_rate_input};
  const std::array<bool, 3> spanned = spanned_acceleration_axes(cov, has_acc, o);
  for (std::size_t a = 0; a < 3; ++a) cand.acceleration[a] = o.acceleration_inputs && spanned[a];
  return cand;
}

// The rows the residual networks train on: x holds every offered input (ResidualInputs' order),
// target per axis what the lead filter and the linear stage of `model` leave of the reference.
struct ResidualRows {
  Eigen::MatrixXd x, target;
};

// 3. Evenly subsampled rows: the steady ones for a memoryless residual (one tap) when there are
// enough (it is to learn static effects, and what the lead filter leaves of the lag through
// chirps is no function of the current rates: a network fitted to it there made held-out steps
// worse), else every training row.
ResidualRows residual_rows(const TrainingRows& t, const SteadyRows& steady, std::size_t rows,
                           const ResidualInputs& full, const GyroModel& model,
                           const GyroTrainOptions& o) {
  const int n = o.axes;
  const std::vector<Checked>& cs = t.series;
  const bool steady_residual = o.rate_taps == 1 && steady.count >= kMinSteadyRows;
  const std::vector<RowRef> picked =
      even_subsample(cs, steady_residual ? &steady.steady : nullptr,
                     steady_residual ? steady.count : rows, o.max_residual_samples);
  const auto count = static_cast<Eigen::Index>(picked.size());
  ResidualRows out{Eigen::MatrixXd(count, full.dimension()), Eigen::MatrixXd(count, n)};
  std::vector<Row> history(static_cast<std::size_t>(std::max(full.max_taps(), model.lead.taps)));
  double buffer[ResidualInputs::kMaxDimension];
  for (Eigen::Index k = 0; k < count; ++k) {
    const auto [si, r] = picked[static_cast<std::size_t>(k)];
    const GyroSeries& s = *cs[si].s;
    for (std::size_t h = 0; h < history.size(); ++h) history[h] = raw_row(s, r >= h ? r - h : 0, n);
    const SensorContext ctx = context_at(s, r, t.temp_rates[si]);
    const double temp = ctx.temp_degC;
    full.gather(history, ctx,
                std::span<double>(buffer, static_cast<std::size_t>(full.dimension())));
    for (int j = 0; j < full.dimension(); ++j) out.x(k, j) = buffer[j];
    Row lin = model.linear.evaluate(
        model.lead.is_identity() ? history[0] : model.lead.apply(history), temp);
    if (ctx.has_acc) model.linear.add_acceleration(ctx.acc_g, lin);
    for (int a = 0; a < n; ++a) out.target(k, a) = s.reference_dps[a][r] - lin[a];
  }
  return out;
}

// The particle-swarm search of axis `axis`' residual on a set of chosen input groups.
struct ResidualSearch {
  const Candidates& cand;
  const ResidualRows& rows;
  Eigen::Index axis;
  const GyroTrainOptions& o;
  const PsoBatchEvaluator& evaluator;

  [[nodiscard]] Dataset data(const std::vector<bool>& chosen) const {
    return Dataset{cand.columns(rows.x, chosen), rows.target.col(axis)};
  }
  [[nodiscard]] Expected<ElmSearchResult> operator()(const std::vector<bool>& chosen,
                                                     ElmSearchOptions opts) const {
    const Dataset d = data(chosen);
    if (o.additive_residuals) opts.input_group = cand.column_groups(chosen);
    return search_elm(d, cand.inputs(chosen).flat_layout(), opts, evaluator);
  }
};

// Forward selection of the inputs: from none, add the candidate whose short search (`sel`) gives
// the lowest hold-out MSE while it lowers the best so far (from linear_mse) by
// min_residual_gain; the temperature only after another input. Each step goes to `steps`.
Expected<std::vector<bool>> forward_selection(const ResidualSearch& search,
                                              const ElmSearchOptions& sel, double linear_mse,
                                              std::vector<std::pair<std::string, double>>& steps) {
  const Candidates& cand = search.cand;
  std::vector<bool> chosen(static_cast<std::size_t>(cand.groups()), false);
  double best = linear_mse;
  for (bool grew = true; grew;) {
    grew = false;
    int best_group = -1;
    double best_mse = best;
    const bool any_leading = cand.inputs(chosen).leading_inputs() > 0;
    for (int grp = 0; grp < cand.groups(); ++grp) {
      if (!cand.offered(grp) || chosen[static_cast<std::size_t>(grp)] ||
          (grp == cand.temperature_group() && !any_leading)) {
        continue;
      }
      std::vector<bool> trial = chosen;
      trial[grp] = true;
      auto r = search(trial, sel);
      if (!r) return r.error();
      if (r.value().best_fitness_mse < best_mse) {
        best_mse = r.value().best_fitness_mse;
        best_group = grp;
      }
    }
    if (best_group >= 0 && best_mse < (1.0 - search.o.min_residual_gain) * best) {
      chosen[static_cast<std::size_t>(best_group)] = true;
      best = best_mse;
      grew = true;
      steps.emplace_back(cand.name(best_group), best_mse);
    }
  }
  return chosen;
}

struct TrainedResidual {
  AxisResidualReport report;
  std::optional<ResidualElm> elm;  // when kept
};

// 3. Axis i's residual network: its inputs, the search, the hold-out and blocked validations
// that keep it or not, and when kept the network trained and refined.
Expected<TrainedResidual> train_residual(int i, const ResidualRows& rows, const Candidates& cand,
                                         const GyroTrainOptions& o,
                                         const PsoBatchEvaluator& evaluator) {
  const std::string at =
      "axis " + std::string(axis_name(static_cast<std::size_t>(i))) + " residual: ";
  const auto failed = [&at](const Error& e, const std::string& step = "") {
    return Error{at + step + e.where, e.what};
  };
  ElmSearchOptions so = o.search, sel = o.selection_search;
  so.residual = sel.residual = false;  // the targets are already the corrections
  const Eigen::Index count = rows.x.rows();
  TrainedResidual out;
  AxisResidualReport& ar = out.report;
  ar.samples = static_cast<std::size_t>(count);
  double held = 0.0;
  Eigen::Index held_rows = 0;
  for (Eigen::Index r = 0; r < count; r += so.holdout_every, ++held_rows) {
    held += rows.target(r, i) * rows.target(r, i);
  }
  ar.linear_holdout_mse_dps2 = held / static_cast<double>(std::max<Eigen::Index>(held_rows, 1));
  const ResidualSearch search{cand, rows, i, o, evaluator};
  std::vector<bool> chosen = cand.all();
  if (o.select_inputs) {
    auto selected = forward_selection(search, sel, ar.linear_holdout_mse_dps2, ar.selection_steps);
    if (!selected) return failed(selected.error());
    chosen = std::move(selected).value();
  }
  ar.inputs = cand.inputs(chosen);
  if (ar.inputs.leading_inputs() > 0) {
    auto found = search(chosen, so);
    if (!found) return failed(found.error());
    ar.search = std::move(found).value();
    // The interleaved hold-out ranks candidates but shares every condition of the run with
    // the training rows; keeping a network needs it to beat the linear stage on conditions
    // it has not seen: blocked cross-validation over contiguous stretches of the rows.
    auto blocked = blocked_validation_mse(search.data(chosen), ar.inputs.flat_layout(),
                                          ar.search.best, o.validation_blocks);
    if (!blocked) return failed(blocked.error());
    ar.blocked_mse_dps2 = blocked.value();
    ar.linear_blocked_mse_dps2 = rows.target.col(i).squaredNorm() / static_cast<double>(count);
    ar.kept =
        ar.search.best_fitness_mse < (1.0 - o.min_residual_gain) * ar.linear_holdout_mse_dps2 &&
        ar.blocked_mse_dps2 < (1.0 - o.min_residual_gain) * ar.linear_blocked_mse_dps2;
  }
  if (ar.kept) {
    const Dataset d = search.data(chosen);
    auto elm = train_elm(d, ar.inputs.flat_layout(), ar.search.best);
    if (!elm) return failed(elm.error());
    auto refined = refine_elm(elm.value(), d, o.refine);
    if (!refined) return failed(refined.error(), "refine: ");
    ar.refine = refined.value();
    out.elm = ResidualElm{ar.inputs, std::move(elm).value()};
  }
  return out;
}

// The envelope keeps the temperature rate and the accelerations only where a residual takes
// them (else a sample outside their ranges would skip residuals that do not look at them); the
// model keeps the temperature-rate filter only when a residual takes the rate.
void keep_needed_context(GyroModel& m, const TemperatureRateFilter& rate_filter) {
  m.temperature_rate = rate_filter;
  m.envelope.has_temp_rate = m.needs_temperature_rate();
  m.envelope.has_acceleration = m.needs_acceleration();
  if (!m.envelope.has_temp_rate) m.envelope.temp_rate_range_degC_per_min = {};
  if (!m.envelope.has_acceleration) m.envelope.acc_range_g = {};
  if (!m.needs_temperature_rate()) m.temperature_rate = TemperatureRateFilter{};
}

// report.training_error and linear_training_error: of the whole model and of its lead filter
// and linear stage alone, through the compensator, on every training row (`rows` of them).
void measure_training_error(const TrainingRows& t, const GyroModel& model, int n, std::size_t rows,
                            GyroTrainReport& report) {
  const auto shared = std::make_shared<const GyroModel>(model);
  GyroModel stage_only = model;
  stage_only.residual = {};
  const auto shared_stage = std::make_shared<const GyroModel>(std::move(stage_only));
  std::array<double, LinearStage::kMaxAxes> sq{}, ab{}, lsq{}, lab{};
  for (const Checked& c : t.series) {
    GyroCompensator comp(shared), stage_comp(shared_stage);
    for (std::size_t r = 0; r < c.end; ++r) {
      const Row raw = raw_row(*c.s, r, n);
      const SensorContext ctx = context_at(*c.s, r, {});
      const GyroOutput out = comp.correct(raw, ctx);
      const Row lin = stage_comp.correct(raw, ctx).rate_dps;
      if (r < c.begin) continue;
      for (int a = 0; a < n; ++a) {
        const double e = out.rate_dps[a] - c.s->reference_dps[a][r];
        const double le = lin[a] - c.s->reference_dps[a][r];
        sq[a] += e * e;
        ab[a] += std::abs(e);
        lsq[a] += le * le;
        lab[a] += std::abs(le);
      }
    }
  }
  const double nr = static_cast<double>(rows);
  for (int a = 0; a < n; ++a) {
    report.training_error[a] = {sq[a] / nr, ab[a] / nr};
    report.linear_training_error[a] = {lsq[a] / nr, lab[a] / nr};
  }
}

// What the notes say of the lead filter.
std::string lead_note(const GyroTrainReport& report, const GyroTrainOptions& o) {
  if (!report.lead) return "none";
  std::ostringstream notes;
  notes << o.lead_taps << " taps, white-noise gain at most " << o.lead_max_noise_gain
        << ", gain at most " << o.lead_contracts.max_gain_db << " dB, overshoot at most raw + "
        << o.lead_contracts.overshoot_margin_points << " points (identified sensor; blocked "
        << "validation MSE without -> with:";
  for (int a = 0; a < o.axes; ++a) {
    const auto ai = static_cast<std::size_t>(a);
    const SensorDynamics& d = report.lead->filter.sensor[ai];
    notes << " " << axis_name(ai) << " ";
    if (d.none()) {
      notes << "no lag";
    } else {
      notes << "order " << d.order << " " << d.cutoff_hz << " Hz, ";
    }
    notes << report.lead->blocked_mse_identity_dps2[a] << " -> "
          << report.lead->blocked_mse_filter_dps2[a]
          << (report.lead->kept[a] ? ", kept, gain " : ", dropped: ")
          << (report.lead->kept[a] ? std::to_string(report.lead->noise_gain[a])
                                   : report.lead->why[ai]);
    if (a + 1 < o.axes) notes << ";";
  }
  notes << ")";
  return notes.str();
}

// The inputs of a residual, as the notes name them.
std::string inputs_note(const ResidualInputs& in, int n) {
  std::ostringstream notes;
  for (int j = 0; j < n; ++j) {
    if (in.rate_taps[j] > 0) notes << " " << axis_name(static_cast<std::size_t>(j));
  }
  if (in.temperature_rate) notes << " dT/dt";
  for (std::size_t j = 0; j < in.acceleration.size(); ++j) {
    if (in.acceleration[j]) notes << " acc_" << axis_name(j);
  }
  if (in.temperature) notes << " T";
  return notes.str();
}

// The model file's training summary: the notes (every step's choices and figures) and the
// fitness; `why_linear` says why an axis without a residual report has none.
TrainingSummary training_summary(const GyroTrainReport& report, const GyroTrainOptions& o,
                                 const std::string& structure, const Candidates& cand,
                                 std::size_t rows, const char* why_linear) {
  const int n = o.axes;
  const GyroModel& model = report.file.model;
  TrainingSummary s;
  s.method = o.method;
  s.samples = rows;
  std::ostringstream notes;
  notes << "linear stage: " << structure << ", bias degree " << model.linear.bias_degree << ", "
        << to_string(o.linear.loss) << " loss; lead filter: " << lead_note(report, o);
  notes << "; residual inputs from " << o.rate_taps << " tap(s) per axis"
        << (cand.temperature ? ", the temperature" : "")
        << (cand.temperature_rate ? ", its rate" : "");
  for (std::size_t a = 0; a < cand.acceleration.size(); ++a) {
    if (cand.acceleration[a]) notes << ", acc_" << axis_name(a);
  }
  notes << (o.select_inputs ? ", forward selection" : ", all") << "; pso swarm "
        << o.search.pso.swarm_size << ", iterations " << o.search.pso.iterations << ", seed "
        << o.search.pso.seed << ", hold-out 1 in " << o.search.holdout_every;
  double fitness = 0.0;
  for (int a = 0; a < n; ++a) {
    s.mse_dps2 += report.training_error[a].mse / n;
    s.mae_dps += report.training_error[a].mae / n;
    const std::string_view axis = axis_name(static_cast<std::size_t>(a));
    const auto& ar = report.residual[a];
    if (!ar) {
      notes << "; " << axis << ": linear stage only" << why_linear;
      fitness += report.linear_training_error[a].mse / n;
      continue;
    }
    notes << "; " << axis << ": inputs" << inputs_note(ar->inputs, n);
    if (ar->inputs.leading_inputs() == 0) {
      notes << " none (no candidate beat the linear stage), linear stage only";
      fitness += ar->linear_holdout_mse_dps2 / n;
      continue;
    }
    const ElmSpec& b = ar->search.best;
    notes << ", L " << b.hidden_neurons << ", a " << b.activation.a << ", b " << b.activation.b
          << ", c " << b.activation.c << ", hold-out MSE " << ar->search.best_fitness_mse
          << " against " << ar->linear_holdout_mse_dps2 << " linear alone, blocked "
          << ar->blocked_mse_dps2 << " against " << ar->linear_blocked_mse_dps2 << ", "
          << (ar->kept ? "kept" : "dropped");
    fitness += (ar->kept ? ar->search.best_fitness_mse : ar->linear_holdout_mse_dps2) / n;
  }
  s.fitness_mse_dps2 = fitness;
  s.notes = notes.str();
  return s;
}

}  // namespace

ElmSearchOptions GyroTrainOptions::default_search() { return make_default_search(); }

ElmSearchOptions GyroTrainOptions::default_selection_search() {
  ElmSearchOptions o = make_default_search();
  o.pso.swarm_size = 10;
  o.pso.iterations = 4;
  return o;
}

Status GyroTrainOptions::validate() const {
  if (axes < 1 || axes > LinearStage::kMaxAxes) return Error{"axes", "must be in [1, 3]"};
  if (bias_degree && (*bias_degree < 0 || *bias_degree > LinearStage::kMaxBiasDegree)) {
    return Error{"bias_degree", "must be in [0, 3]"};
  }
  if (!std::isfinite(min_temp_span_degC) || min_temp_span_degC < 0) {
    return Error{"min_temp_span_degC", "must be finite and >= 0"};
  }
  if (max_linear_samples < 10) return Error{"max_linear_samples", "must be >= 10"};
  if (!(max_linear_reference_step_dps >= 0.0) || !std::isfinite(max_linear_reference_step_dps)) {
    return Error{"max_linear_reference_step_dps", "must be finite and >= 0"};
  }
  if (lead_taps < 1 || lead_taps > LeadFilter::kMaxTaps) {
    return Error{"lead_taps", "must be in [1, 32], got " + std::to_string(lead_taps)};
  }
  if (!std::isfinite(sample_rate_hz) || sample_rate_hz <= 0.0) {
    return Error{"sample_rate_hz", "must be finite and > 0"};
  }
  if (rate_taps < 1 || rate_taps > ResidualInputs::kMaxTaps) {
    return Error{"rate_taps", "must be in [1, 16], got " + std::to_string(rate_taps)};
  }
  if (search.fitness != Fitness::kHoldout) {
    return Error{"search.fitness", "must be the hold-out fitness (the residual is kept on it)"};
  }
  if (auto s = search.validate(); !s) return Error{"search." + s.error().where, s.error().what};
  if (selection_search.fitness != Fitness::kHoldout) {
    return Error{"selection_search.fitness", "must be the hold-out fitness"};
  }
  if (auto s = selection_search.validate(); !s) {
    return Error{"selection_search." + s.error().where, s.error().what};
  }
  if (max_residual_samples < 50) return Error{"max_residual_samples", "must be >= 50"};
  if (!std::isfinite(min_acc_span_g) || min_acc_span_g < 0.0) {
    return Error{"min_acc_span_g", "must be finite and >= 0"};
  }
  if (auto s = TemperatureRateFilter{temperature_rate_time_constant_s, sample_rate_hz}.validate();
      !s) {
    return Error{"temperature_rate_" + s.error().where, s.error().what};
  }
  if (!(max_leverage > 0.0) || !std::isfinite(max_leverage)) {
    return Error{"max_leverage", "must be finite and > 0"};
  }
  if (validation_blocks < 2 || validation_blocks > 100) {
    return Error{"validation_blocks", "must be in [2, 100]"};
  }
  if (!(min_residual_gain >= 0.0 && min_residual_gain < 1.0)) {
    return Error{"min_residual_gain", "must be in [0, 1)"};
  }
  return Done{};
}

Expected<GyroTrainReport> train_gyro_model(std::span<const GyroSeries> series,
                                           const GyroTrainOptions& o,
                                           const PsoBatchEvaluator& evaluator) {
  if (auto s = o.validate(); !s) return s.error();
  const int n = o.axes;
  const TemperatureRateFilter rate_filter{o.temperature_rate_time_constant_s, o.sample_rate_hz};
  auto prepared = training_rows(series, n, rate_filter);
  if (!prepared) return prepared.error();
  const TrainingRows& t = prepared.value();
  const Coverage cov = training_coverage(t, n);  // 2., first: step 1 uses its ranges
  const bool temperature_varies = t.has_temp && cov.t_hi - cov.t_lo >= o.min_temp_span_degC;

  GyroTrainReport report;
  const SteadyRows steady = steady_rows(t.series, n, o.max_linear_reference_step_dps);
  auto linear = fit_linear_step(t, cov, steady, temperature_varies, o);  // 1.
  if (!linear) return linear.error();
  report.linear = std::move(linear.value().fit);
  GyroModelFile& file = report.file;
  for (int a = 0; a < n; ++a) {
    file.axis_names.push_back(std::string(axis_name(static_cast<std::size_t>(a))));
  }
  file.model.linear = report.linear.stage;
  file.model.envelope = cov.envelope;
  file.trained_only_on_constant_rates = cov.constant_rates;  // 4.

  file.model.lead = LeadFilter::identity(n);
  auto lead = fit_lead_step(t, cov, file.model.linear, o);  // 1b.
  if (!lead) return lead.error();
  if (lead.value()) {
    file.model.lead = lead.value()->filter;
    report.lead = std::move(lead).value();
  }

  const Candidates cand = residual_candidates(cov, t.has_acc, temperature_varies, o);  // 3.
  // A hold-out split and a blocked validation need rows to spare.
  const bool enough_rows = cov.rows >= kMinResidualRows;
  if (o.residuals && enough_rows && !cov.constant_rates) {
    const ResidualRows rows =
        residual_rows(t, steady, cov.rows, cand.inputs(cand.all()), file.model, o);
    for (int i = 0; i < n; ++i) {
      auto axis = train_residual(i, rows, cand, o, evaluator);
      if (!axis) return axis.error();
      if (axis.value().elm) {
        file.model.residual[static_cast<std::size_t>(i)] = std::move(axis.value().elm);
      }
      report.residual[static_cast<std::size_t>(i)] = std::move(axis.value().report);
    }
  }
  keep_needed_context(file.model, rate_filter);
  if (auto s = file.model.validate(); !s) {
    return Error{"trained model: " + s.error().where, s.error().what};
  }

  measure_training_error(t, file.model, n, cov.rows, report);
  const char* why_linear = !o.residuals         ? ""
                           : cov.constant_rates ? " (constant rates only: a network would learn "
                                                  "the training rates, not the gyro)"
                           : !enough_rows       ? " (too few rows for a residual network)"
                                                : "";
  file.training = training_summary(report, o, linear.value().structure, cand, cov.rows, why_linear);
  return report;
}

}  // namespace gyrogate::model::training
