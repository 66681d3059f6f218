#include "calib/sim/gyro_error_model.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <optional>
#include <string>

namespace gyrogate::calib {
namespace {

// sqrt(2 ln 2 / pi): Allan deviation of flicker rate noise per unit B (IEEE Std 952).
const double kFlickerFloorPerB = std::sqrt(2.0 * std::numbers::ln2 / std::numbers::pi);

// Allan variance of a stationary first-order Gauss-Markov process of unit variance and
// correlation time T, at averaging time tau (x = tau / T):
//   AVAR = 2 T^2 / tau^2 * (x - 3/2 + 2 e^-x - e^-2x / 2).
// For small x the bracket cancels badly; its series sum_{n>=3} (-1)^n (2 - 2^(n-1)) x^n / n!
// is used there.
double gauss_markov_allan_variance(double correlation_time_s, double tau_s) {
  const double x = tau_s / correlation_time_s;
  double bracket = 0.0;
  if (x < 0.5) {
    double power = x * x * x;  // x^n
    double factorial = 6.0;    // n!
    for (int n = 3; n < 30; ++n) {
      const double sign = (n % 2 == 0) ? 1.0 : -1.0;
      bracket += sign * (2.0 - std::ldexp(1.0, n - 1)) * power / factorial;
      power *= x;
      factorial *= n + 1;
    }
  } else {
    bracket = x - 1.5 + 2.0 * std::exp(-x) - 0.5 * std::exp(-2.0 * x);
  }
  return 2.0 / (x * x) * bracket;
}

Error field_error(const std::string& field, double value, const std::string& rule) {
  return Error{field, "must be " + rule + ", got " + std::to_string(value)};
}

std::optional<Error> check_axis(const AxisErrorParams& p, const std::string& axis) {
  const struct {
    const char* name;
    double value;
    bool non_negative;
  } fields[] = {
      {"quantisation_deg", p.quantisation_deg, true},
      {"arw_dps_per_sqrt_hz", p.arw_dps_per_sqrt_hz, true},
      {"bias_instability_dps", p.bias_instability_dps, true},
      {"rrw_dps_per_sqrt_s", p.rrw_dps_per_sqrt_s, true},
      {"rate_ramp_dps_per_s", p.rate_ramp_dps_per_s, false},
      {"bias_dps", p.bias_dps, false},
      {"scale_factor_error", p.scale_factor_error, false},
      {"nonlinearity_per_dps", p.nonlinearity_per_dps, false},
      {"bias_temp_coeff_dps_per_degC", p.bias_temp_coeff_dps_per_degC, false},
      {"scale_temp_coeff_per_degC", p.scale_temp_coeff_per_degC, false},
      {"g_sensitivity_dps_per_g[0]", p.g_sensitivity_dps_per_g[0], false},
      {"g_sensitivity_dps_per_g[1]", p.g_sensitivity_dps_per_g[1], false},
      {"g_sensitivity_dps_per_g[2]", p.g_sensitivity_dps_per_g[2], false},
      {"g2_sensitivity_dps_per_g2[0]", p.g2_sensitivity_dps_per_g2[0], false},
      {"g2_sensitivity_dps_per_g2[1]", p.g2_sensitivity_dps_per_g2[1], false},
      {"g2_sensitivity_dps_per_g2[2]", p.g2_sensitivity_dps_per_g2[2], false},
      {"scale_asymmetry", p.scale_asymmetry, false},
      {"cubic_per_dps2", p.cubic_per_dps2, false},
      {"bias_temp_quadratic_dps_per_degC2", p.bias_temp_quadratic_dps_per_degC2, false},
      {"bias_temp_cubic_dps_per_degC3", p.bias_temp_cubic_dps_per_degC3, false},
      {"thermal_hysteresis_dps", p.thermal_hysteresis_dps, false},
      {"bias_temp_rate_dps_per_degC_per_min", p.bias_temp_rate_dps_per_degC_per_min, false},
  };
  for (const auto& field : fields) {
    const std::string where = axis + "." + field.name;
    if (!std::isfinite(field.value)) return field_error(where, field.value, "finite");
    if (field.non_negative && field.value < 0.0) return field_error(where, field.value, ">= 0");
  }
  if (p.scale_factor_error <= -1.0) {
    return field_error(axis + ".scale_factor_error", p.scale_factor_error, "> -1");
  }
  return std::nullopt;
}

std::optional<Error> check_misalignment(const GyroErrorParams& params) {
  for (std::size_t a = 0; a < 3; ++a) {
    for (std::size_t j = 0; j < 3; ++j) {
      const double value = params.misalignment[a][j];
      const std::string where =
          "misalignment[" + std::to_string(a) + "][" + std::to_string(j) + "]";
      if (!std::isfinite(value)) return field_error(where, value, "finite");
      if (a == j && value != 0.0) {
        return field_error(where, value, "0 (a diagonal entry: the scale error is s)");
      }
      if (!params.has_z && (a == 2 || j == 2) && value != 0.0) {
        return field_error(where, value, "0 on a two-axis gyro (has_z false)");
      }
    }
  }
  return std::nullopt;
}

}  // namespace

double quantisation_deg_from_rate_lsb(double lsb_dps, double sample_rate_hz) {
  return lsb_dps / sample_rate_hz / std::sqrt(12.0);
}

double quantisation_step_deg(double quantisation_deg) { return std::sqrt(12.0) * quantisation_deg; }

double TemperatureProfile::at(double t_s) const {
  if (ramp_degC_per_min > 0.0) {
    if (t_s <= 0.0) return start_degC;
    const double ramp_s = settled_after_s();
    if (t_s >= ramp_s) return final_degC;
    return start_degC + (final_degC - start_degC) * (t_s / ramp_s);
  }
  if (t_s <= 0.0) return start_degC;
  return final_degC + (start_degC - final_degC) * std::exp(-t_s / time_constant_s);
}

double TemperatureProfile::settled_after_s() const {
  if (start_degC == final_degC) return 0.0;
  if (ramp_degC_per_min > 0.0) return 60.0 * std::abs(final_degC - start_degC) / ramp_degC_per_min;
  return 5.0 * time_constant_s;
}

Status TemperatureProfile::validate() const {
  if (!std::isfinite(start_degC)) return field_error("start_degC", start_degC, "finite");
  if (!std::isfinite(final_degC)) return field_error("final_degC", final_degC, "finite");
  if (!std::isfinite(time_constant_s) || time_constant_s <= 0.0) {
    return field_error("time_constant_s", time_constant_s, "finite and > 0");
  }
  if (!std::isfinite(ramp_degC_per_min) || ramp_degC_per_min < 0.0) {
    return field_error("ramp_degC_per_min", ramp_degC_per_min, "finite and >= 0");
  }
  return Done{};
}

Status validate(const GyroErrorParams& params) {
  if (std::optional<Error> error = check_axis(params.x, "x")) return *error;
  if (std::optional<Error> error = check_axis(params.y, "y")) return *error;
  if (params.has_z) {
    if (std::optional<Error> error = check_axis(params.z, "z")) return *error;
  }
  if (std::optional<Error> error = check_misalignment(params)) return *error;
  const BiasInstabilityShape& shape = params.bias_instability;
  if (shape.processes < 1 || shape.processes > 8) {
    return Error{"bias_instability.processes",
                 "must be in [1, 8], got " + std::to_string(shape.processes)};
  }
  if (!std::isfinite(shape.min_correlation_time_s) || shape.min_correlation_time_s <= 0.0) {
    return field_error("bias_instability.min_correlation_time_s", shape.min_correlation_time_s,
                       "finite and > 0");
  }
  if (!std::isfinite(shape.max_correlation_time_s) ||
      shape.max_correlation_time_s < shape.min_correlation_time_s ||
      (shape.processes > 1 && shape.max_correlation_time_s == shape.min_correlation_time_s)) {
    return field_error("bias_instability.max_correlation_time_s", shape.max_correlation_time_s,
                       "finite and > min_correlation_time_s (" +
                           std::to_string(shape.min_correlation_time_s) +
                           ") when processes > 1, >= it otherwise");
  }
  if (Status status = params.temperature.validate(); !status.ok()) {
    return Error{"temperature." + status.error().where, status.error().what};
  }
  if (params.bandwidth.order != 1 && params.bandwidth.order != 2) {
    return Error{"bandwidth.order",
                 "must be 1 or 2, got " + std::to_string(params.bandwidth.order)};
  }
  if (!std::isfinite(params.bandwidth.cutoff_hz) || params.bandwidth.cutoff_hz < 0.0) {
    return field_error("bandwidth.cutoff_hz", params.bandwidth.cutoff_hz,
                       "finite and >= 0 (0: no filter)");
  }
  if (!std::isfinite(params.reference_temp_degC)) {
    return field_error("reference_temp_degC", params.reference_temp_degC, "finite");
  }
  if (!std::isfinite(params.thermal_hysteresis_width_degC) ||
      params.thermal_hysteresis_width_degC <= 0.0) {
    return field_error("thermal_hysteresis_width_degC", params.thermal_hysteresis_width_degC,
                       "finite and > 0");
  }
  if (!std::isfinite(params.temperature_rate_time_constant_s) ||
      params.temperature_rate_time_constant_s < 0.0) {
    return field_error("temperature_rate_time_constant_s", params.temperature_rate_time_constant_s,
                       "finite and >= 0 (0: no filter)");
  }
  const AccelerometerParams& acc = params.accelerometer;
  if (!std::isfinite(acc.noise_density_g_per_sqrt_hz) || acc.noise_density_g_per_sqrt_hz < 0.0) {
    return field_error("accelerometer.noise_density_g_per_sqrt_hz", acc.noise_density_g_per_sqrt_hz,
                       "finite and >= 0");
  }
  if (!std::isfinite(acc.bandwidth_hz) || acc.bandwidth_hz < 0.0) {
    return field_error("accelerometer.bandwidth_hz", acc.bandwidth_hz, "finite and >= 0");
  }
  return Done{};
}

bool AxisErrorParams::has_nonlinear_terms() const {
  for (std::size_t j = 0; j < 3; ++j) {
    if (g_sensitivity_dps_per_g[j] != 0.0 || g2_sensitivity_dps_per_g2[j] != 0.0) return true;
  }
  return scale_asymmetry != 0.0 || cubic_per_dps2 != 0.0 ||
         bias_temp_quadratic_dps_per_degC2 != 0.0 || bias_temp_cubic_dps_per_degC3 != 0.0 ||
         thermal_hysteresis_dps != 0.0 || bias_temp_rate_dps_per_degC_per_min != 0.0;
}

bool GyroErrorParams::has_nonlinear_terms() const {
  return x.has_nonlinear_terms() || y.has_nonlinear_terms() || (has_z && z.has_nonlinear_terms());
}

namespace {

constexpr std::array<std::string_view, kNonlinearTerms.size()> kNonlinearTermNames = {
    "g_sensitivity",   "g2_sensitivity",     "scale_asymmetry", "cubic",
    "bias_temp_curve", "thermal_hysteresis", "bias_temp_rate"};

// Sets the parts of `axis` that belong to `term` to 0.
void clear_term(AxisErrorParams& axis, NonlinearTerm term) {
  switch (term) {
    case NonlinearTerm::g_sensitivity:
      axis.g_sensitivity_dps_per_g = {};
      break;
    case NonlinearTerm::g2_sensitivity:
      axis.g2_sensitivity_dps_per_g2 = {};
      break;
    case NonlinearTerm::scale_asymmetry:
      axis.scale_asymmetry = 0.0;
      break;
    case NonlinearTerm::cubic:
      axis.cubic_per_dps2 = 0.0;
      break;
    case NonlinearTerm::bias_temp_curve:
      axis.bias_temp_quadratic_dps_per_degC2 = 0.0;
      axis.bias_temp_cubic_dps_per_degC3 = 0.0;
      break;
    case NonlinearTerm::thermal_hysteresis:
      axis.thermal_hysteresis_dps = 0.0;
      break;
    case NonlinearTerm::bias_temp_rate:
      axis.bias_temp_rate_dps_per_degC_per_min = 0.0;
      break;
  }
}

}  // namespace

std::string_view nonlinear_term_name(NonlinearTerm term) {
  return kNonlinearTermNames[static_cast<std::size_t>(term)];
}

Expected<NonlinearTerm> parse_nonlinear_term(std::string_view name, std::string_view where) {
  std::string known;
  for (std::size_t i = 0; i < kNonlinearTerms.size(); ++i) {
    if (kNonlinearTermNames[i] == name) return kNonlinearTerms[i];
    known += (known.empty() ? "" : ", ") + std::string(kNonlinearTermNames[i]);
  }
  return Error{std::string(where),
               "unknown error term '" + std::string(name) + "' (known: " + known + ")"};
}

GyroErrorParams without_nonlinear_terms(const GyroErrorParams& params) {
  return with_nonlinear_terms_only(params, {});
}

GyroErrorParams with_nonlinear_terms_only(const GyroErrorParams& params,
                                          std::span<const NonlinearTerm> kept) {
  GyroErrorParams out = params;
  for (const NonlinearTerm term : kNonlinearTerms) {
    bool keep = false;
    for (const NonlinearTerm k : kept) keep = keep || k == term;
    if (keep) continue;
    for (AxisErrorParams* axis : {&out.x, &out.y, &out.z}) clear_term(*axis, term);
  }
  return out;
}

Matrix3 sensing_matrix(const GyroErrorParams& params) {
  Matrix3 a = params.misalignment;
  const AxisErrorParams* axes[3] = {&params.x, &params.y, &params.z};
  for (std::size_t i = 0; i < 3; ++i) {
    a[i][i] = (i < 2 || params.has_z) ? 1.0 + axes[i]->scale_factor_error : 0.0;
  }
  return a;
}

std::vector<double> bias_instability_correlation_times_s(const BiasInstabilityShape& shape) {
  std::vector<double> times;
  const int count = shape.processes;
  const double ratio = shape.max_correlation_time_s / shape.min_correlation_time_s;
  for (int i = 0; i < count; ++i) {
    const double fraction = count > 1 ? static_cast<double>(i) / (count - 1) : 0.0;
    times.push_back(shape.min_correlation_time_s * std::pow(ratio, fraction));
  }
  return times;
}

double bias_instability_process_std_dps(double bias_instability_dps,
                                        const BiasInstabilityShape& shape) {
  if (bias_instability_dps == 0.0) return 0.0;
  const std::vector<double> times = bias_instability_correlation_times_s(shape);
  // Geometric mean of the unit-variance sum's Allan deviation over tau in [2 min, 2 max],
  // 20 points per decade (at least one point).
  const double tau_lo = 2.0 * shape.min_correlation_time_s;
  const double tau_hi = 2.0 * shape.max_correlation_time_s;
  const double decades = std::log10(tau_hi / tau_lo);
  const int points = 1 + static_cast<int>(std::ceil(decades * 20.0));
  double log_sum = 0.0;
  for (int j = 0; j < points; ++j) {
    const double fraction = points > 1 ? static_cast<double>(j) / (points - 1) : 0.0;
    const double tau = tau_lo * std::pow(tau_hi / tau_lo, fraction);
    double avar = 0.0;
    for (double time : times) avar += gauss_markov_allan_variance(time, tau);
    log_sum += 0.5 * std::log(avar);
  }
  const double unit_adev = std::exp(log_sum / points);
  return kFlickerFloorPerB * bias_instability_dps / unit_adev;
}

GyroErrorGenerator::AxisState::AxisState(const AxisErrorParams& p,
                                         const BiasInstabilityShape& shape,
                                         const LowPassFilter& filter, double sample_rate_hz,
                                         std::uint64_t seed, std::uint64_t axis)
    : white(derive_seed(seed, 8 * axis + 0)),
      random_walk(derive_seed(seed, 8 * axis + 1)),
      flicker(derive_seed(seed, 8 * axis + 2)),
      white_std_dps(p.arw_dps_per_sqrt_hz * std::sqrt(sample_rate_hz)),
      random_walk_step_std_dps(p.rrw_dps_per_sqrt_s * std::sqrt(1.0 / sample_rate_hz)),
      quant_step_deg(quantisation_step_deg(p.quantisation_deg)),
      bandwidth(filter),
      accelerometer(derive_seed(seed, 8 * axis + 3)) {
  if (p.bias_instability_dps > 0.0) {
    const double sigma = bias_instability_process_std_dps(p.bias_instability_dps, shape);
    const double dt_s = 1.0 / sample_rate_hz;
    for (double correlation_time_s : bias_instability_correlation_times_s(shape)) {
      gm_decay.push_back(std::exp(-dt_s / correlation_time_s));
      gm_drive_dps.push_back(sigma * std::sqrt(-std::expm1(-2.0 * dt_s / correlation_time_s)));
      gm_state_dps.push_back(sigma * flicker.normal());  // stationary start
    }
  }
}

Expected<GyroErrorGenerator> GyroErrorGenerator::create(const GyroErrorParams& params,
                                                        double sample_rate_hz, std::uint64_t seed) {
  if (Status status = validate(params); !status.ok()) return status.error();
  if (!std::isfinite(sample_rate_hz) || sample_rate_hz <= 0.0) {
    return field_error("sample_rate_hz", sample_rate_hz, "finite and > 0");
  }
  // A bandwidth at or above half the sample rate is left out (see the header).
  SensorBandwidth bandwidth = params.bandwidth;
  if (bandwidth.cutoff_hz >= 0.5 * sample_rate_hz) bandwidth.cutoff_hz = 0.0;
  Expected<LowPassFilter> filter = LowPassFilter::create(bandwidth, sample_rate_hz);
  if (!filter.ok()) return filter.error();
  return GyroErrorGenerator(params, filter.value(), sample_rate_hz, seed);
}

GyroErrorGenerator::GyroErrorGenerator(const GyroErrorParams& params, const LowPassFilter& filter,
                                       double sample_rate_hz, std::uint64_t seed)
    : params_(params),
      sample_rate_hz_(sample_rate_hz),
      dt_s_(1.0 / sample_rate_hz),
      x_(params.x, params.bias_instability, filter, sample_rate_hz, seed, 0),
      y_(params.y, params.bias_instability, filter, sample_rate_hz, seed, 1),
      // Without z, a perfect z: its parameters are not validated then, nor ever used.
      z_(params.has_z ? params.z : AxisErrorParams{}, params.bias_instability, filter,
         sample_rate_hz, seed, 2) {
  if (params.temperature_rate_time_constant_s > 0.0) {
    temp_rate_decay_ = std::exp(-dt_s_ / params.temperature_rate_time_constant_s);
  }
  const AccelerometerParams& acc = params.accelerometer;
  if (acc.present) {
    accelerometer_noise_std_g_ = acc.noise_density_g_per_sqrt_hz *
                                 std::sqrt(std::min(acc.bandwidth_hz, 0.5 * sample_rate_hz));
  }
}

double GyroErrorGenerator::time_s() const {
  return static_cast<double>(sample_index_) / sample_rate_hz_;
}

double GyroErrorGenerator::nonlinear_dps(const AxisErrorParams& p, double true_dps,
                                         const SensorTruth& truth) const {
  const std::array<double, 3>& f = truth.specific_force_g;
  const double delta_temp_degC = truth.temp_degC - params_.reference_temp_degC;
  double sum = 0.0;
  for (std::size_t j = 0; j < 3; ++j) {
    sum += p.g_sensitivity_dps_per_g[j] * f[j] + p.g2_sensitivity_dps_per_g2[j] * f[j] * f[j];
  }
  sum += 0.5 * p.scale_asymmetry * std::abs(true_dps) +
         p.cubic_per_dps2 * true_dps * true_dps * true_dps;
  sum += (p.bias_temp_quadratic_dps_per_degC2 + p.bias_temp_cubic_dps_per_degC3 * delta_temp_degC) *
         delta_temp_degC * delta_temp_degC;
  sum += p.thermal_hysteresis_dps * hysteresis_state_ +
         p.bias_temp_rate_dps_per_degC_per_min * temp_rate_degC_per_min_;
  return sum;
}

GyroErrorGenerator::AxisOutput GyroErrorGenerator::axis_output(const AxisErrorParams& p,
                                                               AxisState& state, double true_dps,
                                                               double cross_dps, double t_s,
                                                               const SensorTruth& truth) {
  // The order of the additions is that of the model before the temperature's scale term and the
  // bandwidth, so that with both zero every raw value is bit-identical to it; the nonlinear terms
  // are added after it, and only when the axis has one.
  const double delta_temp_degC = truth.temp_degC - params_.reference_temp_degC;
  double sensed =
      (1.0 + p.scale_factor_error + p.scale_temp_coeff_per_degC * delta_temp_degC) * true_dps +
      p.nonlinearity_per_dps * true_dps * true_dps + cross_dps + p.bias_dps +
      p.bias_temp_coeff_dps_per_degC * delta_temp_degC + p.rate_ramp_dps_per_s * t_s;
  if (p.has_nonlinear_terms()) sensed += nonlinear_dps(p, true_dps, truth);
  double rate = state.bandwidth.next(sensed) + state.random_walk_dps;
  double floor = state.random_walk_dps;
  for (std::size_t i = 0; i < state.gm_state_dps.size(); ++i) {
    rate += state.gm_state_dps[i];
    floor += state.gm_state_dps[i];
    state.gm_state_dps[i] =
        state.gm_decay[i] * state.gm_state_dps[i] + state.gm_drive_dps[i] * state.flicker.normal();
  }
  if (state.white_std_dps > 0.0) {
    const double white = state.white_std_dps * state.white.normal();
    rate += white;
    floor += white;
  }
  if (state.random_walk_step_std_dps > 0.0) {
    state.random_walk_dps += state.random_walk_step_std_dps * state.random_walk.normal();
  }
  if (state.quant_step_deg > 0.0) {
    state.quant_residual_deg += rate * dt_s_;
    const double quanta = std::round(state.quant_residual_deg / state.quant_step_deg);
    state.quant_residual_deg -= quanta * state.quant_step_deg;
    const double quantised = quanta * (state.quant_step_deg * sample_rate_hz_);
    floor += quantised - rate;
    rate = quantised;
  }
  return {rate, floor};
}

GyroSample GyroErrorGenerator::next(double true_x_dps, double true_y_dps, double true_z_dps) {
  return next_with_temperature(true_x_dps, true_y_dps, true_z_dps,
                               params_.temperature.at(time_s()));
}

GyroSample GyroErrorGenerator::next_with_temperature(double true_x_dps, double true_y_dps,
                                                     double true_z_dps, double temp_degC) {
  SensorTruth truth;
  truth.rate_dps = {true_x_dps, true_y_dps, true_z_dps};
  truth.temp_degC = temp_degC;
  return next_with(truth);
}

GyroSample GyroErrorGenerator::next_with(const SensorTruth& truth) {
  const double t_s = time_s();
  const double true_x_dps = truth.rate_dps[0];
  const double true_y_dps = truth.rate_dps[1];
  const double true_z_dps = truth.rate_dps[2];
  const double temp_degC = truth.temp_degC;
  // The thermal states, from the temperature's change since the previous sample.
  if (has_previous_temp_) {
    const double delta_degC = temp_degC - previous_temp_degC_;
    if (delta_degC != 0.0) {
      const double target = delta_degC > 0.0 ? 1.0 : -1.0;
      hysteresis_state_ +=
          (target - hysteresis_state_) *
          -std::expm1(-std::abs(delta_degC) / params_.thermal_hysteresis_width_degC);
    }
    const double rate_degC_per_min = delta_degC * sample_rate_hz_ * 60.0;
    temp_rate_degC_per_min_ =
        temp_rate_decay_ * temp_rate_degC_per_min_ + (1.0 - temp_rate_decay_) * rate_degC_per_min;
  }
  has_previous_temp_ = true;
  previous_temp_degC_ = temp_degC;
  const Matrix3& m = params_.misalignment;
  GyroSample sample;
  sample.temp_degC = temp_degC;
  // Without z, M's z column is 0, so w_z adds exactly 0 and x and y are those of a two-axis gyro.
  const AxisOutput x = axis_output(params_.x, x_, true_x_dps,
                                   m[0][1] * true_y_dps + m[0][2] * true_z_dps, t_s, truth);
  const AxisOutput y = axis_output(params_.y, y_, true_y_dps,
                                   m[1][0] * true_x_dps + m[1][2] * true_z_dps, t_s, truth);
  sample.raw_x_dps = x.raw_dps;
  sample.floor_x_dps = x.floor_dps;
  sample.raw_y_dps = y.raw_dps;
  sample.floor_y_dps = y.floor_dps;
  if (params_.has_z) {
    const AxisOutput z = axis_output(params_.z, z_, true_z_dps,
                                     m[2][0] * true_x_dps + m[2][1] * true_y_dps, t_s, truth);
    sample.raw_z_dps = z.raw_dps;
    sample.floor_z_dps = z.floor_dps;
  }
  if (params_.accelerometer.present) {
    AxisState* states[3] = {&x_, &y_, &z_};
    for (std::size_t j = 0; j < 3; ++j) {
      sample.acc_g[j] = truth.specific_force_g[j];
      if (accelerometer_noise_std_g_ > 0.0) {
        sample.acc_g[j] += accelerometer_noise_std_g_ * states[j]->accelerometer.normal();
      }
    }
  }
  ++sample_index_;
  return sample;
}

}  // namespace gyrogate::calib
