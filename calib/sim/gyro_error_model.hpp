// A two- or three-axis MEMS rate-gyro error model: the IEEE Std 952 noise terms plus
// deterministic errors, discretised at a chosen sample rate, producing one raw sample at a time.
//
// The true rate vector w = (w_x, w_y, w_z) is sensed through the 3x3 matrix A = I + S + M
// (sensing_matrix()): S diagonal, the scale-factor errors s_a; M off-diagonal, M[a][j] the
// fraction of the true rate about axis j that axis a senses (misalignment and cross-axis
// sensitivity, one figure per pair). Per axis a present, at sample k, t = k / fs:
//
//   sensed_a     = (1 + s_a + d_a (T(t) - T_ref)) w_a + n2_a w_a^2 + sum_{j != a} M[a][j] w_j
//                + b_a + c_a (T(t) - T_ref) + R_a t                 bias, temperature, rate ramp
//   continuous_a = LP(sensed_a) + rrw_a(t) + bi_a(t) + white_a      bandwidth; K, B, N terms
//
// (the sum is taken in axis order, x before y before z; (A w) with a temperature-dependent
// diagonal, and the non-linearity). A two-axis gyro (has_z false) has no z output, and M's z row
// and column must be zero: w_z does not reach x or y. LP is the sensor's bandwidth
// (calib/sim/low_pass_filter.hpp; none by default): it acts on the sensed rate, the noise terms are
// added after it (the datasheets specify the noise at the output).
//   raw_a        = continuous_a                         if Q_a == 0
//                = (round(theta_k / q) - round(theta_{k-1} / q)) q / dt  otherwise,
//                  theta_k = sum_{j<=k} continuous_a(j) dt,  q = sqrt(12) Q_a
//
// - white_a: N(0, (N_a sqrt(fs))^2), independent per sample (angle random walk N).
// - rrw_a: a random walk starting at 0 with increments N(0, K_a^2 / fs) added after each
//   sample, so Var(rrw_a at t) = K_a^2 t (rate random walk K).
// - bi_a: the sum of P first-order Gauss-Markov processes with correlation times log-spaced
//   over [min, max] (BiasInstabilityShape), of equal variance, started in their stationary
//   distribution; the common standard deviation is chosen so that their Allan deviation,
//   averaged (geometrically) over tau in [2 min, 2 max], equals sqrt(2 ln 2 / pi) B = 0.664 B,
//   the flicker floor of IEEE Std 952. The ripple of that plateau is about +-6 % with one
//   process per decade. Because the processes start stationary, bi_a also adds a random
//   turn-on offset of standard deviation about sqrt(P) * 0.6 B.
// - Quantisation: the angle is accumulated and quantised to steps q, the output rate is the
//   quantised angle increment over dt. Every output is then an integer multiple of q / dt, and
//   the quantisation error of the angle is close to uniform on [-q/2, q/2] (variance q^2 / 12
//   = Q^2) whenever the signal moves by more than q per sample, which gives the Allan
//   signature sqrt(3) Q / tau.
// - T(t): the temperature profile, also reported as the sample's temperature (or a temperature
//   the caller gives per sample: next_with_temperature()).
// - The floor of sample k (GyroSample::floor_*_dps): raw_a - LP(sensed_a), the sum of the noise
//   terms rrw_a + bi_a + white_a and of the quantisation error: the part of the error that no
//   memoryless calibration (a function of the raw rates and the temperature) can remove. It is
//   computed as that sum of terms, not as a difference, so with one term alone it is that
//   term's draw exactly. The rate ramp R t and the bandwidth's lag are deterministic and not in
//   it.
//
// The nonlinear and environmental terms (issue 27; every one 0 by default, and a gyro with all of
// them 0 gives raw values bit-identical to the model above): per axis a, with f the specific
// force in the sensor frame [g] (SensorTruth::specific_force_g: what an accelerometer reads,
// +1 g on an axis pointing up at rest), dT = T - T_ref, Tdot the rate of temperature change
// [degC/min] and h the thermal hysteresis state,
//
//   sensed_a += G_a . f  +  V_a . (f_x^2, f_y^2, f_z^2)          g- and g^2-sensitivity
//             + (k_a / 2) |w_a|  +  n3_a w_a^3                    scale asymmetry, cubic
//             + c2_a dT^2 + c3_a dT^3                             bias over temperature, curve
//             + H_a h  +  r_a Tdot                                hysteresis, rate of change
//
// added as one sum after the terms above (so with all of them 0 the sum is not added at all).
// - k_a, the scale-factor asymmetry: the scale factor is (1 + s) + k/2 for w > 0 and (1 + s) - k/2
//   for w < 0 (k = (SF+ - SF-) / SF, IEEE Std 528's definition); n3_a < 0 compresses the output
//   near full scale.
// - h in [-1, 1], a play (relaxation) state driven by the temperature's direction: after each
//   sample whose temperature changed by delta (the first sample: none),
//     h <- h + (sign(delta) - h) (1 - exp(-|delta| / W)),  W = thermal_hysteresis_width_degC,
//   so h tends to +1 while warming and to -1 while cooling, stays where it is at constant T, and
//   starts at 0; at the same T the bias differs by up to 2 H_a between warming and cooling.
// - Tdot: the temperature's per-sample difference times fs, in degC/min, through a first-order
//   low-pass of time constant temperature_rate_time_constant_s (the die's thermal gradient
//   follows the case's rate of change with a lag; 0 = none): a step of the temperature (two plan
//   segments at different constant temperatures) gives an impulse of area step * 60 degC/min s.
// These terms are not part of the floor (they are deterministic, given f, T and its history).
//
// Units: all coefficients in deg/s and seconds (see the field names); helpers below convert
// from datasheet units.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <string_view>
#include <vector>

#include "base/expected.hpp"
#include "calib/sim/low_pass_filter.hpp"
#include "calib/sim/normal_source.hpp"

namespace gyrogate::calib {

inline constexpr double kDefaultSampleRateHz = 2000.0;  // the paper's 2 kHz

// --- Datasheet units -> the model's units (deg/s and s), and back. ---------------------------
// N: deg/sqrt(h) -> deg/s/sqrt(Hz) (= deg/sqrt(s)): divide by 60.
[[nodiscard]] constexpr double arw_dps_per_sqrt_hz_from_deg_per_sqrt_h(double n_deg_per_sqrt_h) {
  return n_deg_per_sqrt_h / 60.0;
}
[[nodiscard]] constexpr double arw_deg_per_sqrt_h_from_dps_per_sqrt_hz(double n_dps_per_sqrt_hz) {
  return n_dps_per_sqrt_hz * 60.0;
}
// B (and any bias): deg/h -> deg/s: divide by 3600.
[[nodiscard]] constexpr double dps_from_deg_per_h(double deg_per_h) { return deg_per_h / 3600.0; }
[[nodiscard]] constexpr double deg_per_h_from_dps(double dps) { return dps * 3600.0; }
// K: deg/h/sqrt(h) -> deg/s/sqrt(s): divide by 3600 * 60.
[[nodiscard]] constexpr double rrw_dps_per_sqrt_s_from_deg_per_h_per_sqrt_h(double k) {
  return k / (3600.0 * 60.0);
}
[[nodiscard]] constexpr double rrw_deg_per_h_per_sqrt_h_from_dps_per_sqrt_s(double k) {
  return k * 3600.0 * 60.0;
}
// R: deg/h^2 -> deg/s^2: divide by 3600^2.
[[nodiscard]] constexpr double ramp_dps_per_s_from_deg_per_h2(double r) {
  return r / (3600.0 * 3600.0);
}
[[nodiscard]] constexpr double ramp_deg_per_h2_from_dps_per_s(double r) {
  return r * 3600.0 * 3600.0;
}
// Q: the angle quantisation step q of a gyro with rate resolution lsb_dps per sample at
// sample_rate_hz is lsb_dps / fs degrees; Q = q / sqrt(12) (IEEE Std 952, uniform error).
[[nodiscard]] double quantisation_deg_from_rate_lsb(double lsb_dps, double sample_rate_hz);
// The angle step q (deg) that gives the quantisation coefficient Q (deg): q = sqrt(12) Q.
[[nodiscard]] double quantisation_step_deg(double quantisation_deg);

// Error terms of one axis. Zero everywhere means a perfect gyro.
struct AxisErrorParams {
  // IEEE Std 952 noise coefficients, deg/s-and-second units.
  double quantisation_deg = 0.0;      // Q [deg]
  double arw_dps_per_sqrt_hz = 0.0;   // N [deg/s/sqrt(Hz)]
  double bias_instability_dps = 0.0;  // B [deg/s]
  double rrw_dps_per_sqrt_s = 0.0;    // K [deg/s/sqrt(s)]
  double rate_ramp_dps_per_s = 0.0;   // R [deg/s^2], may be negative
  // Deterministic errors.
  double bias_dps = 0.0;                      // constant bias b [deg/s]
  double scale_factor_error = 0.0;            // s, fraction: 0.01 = 1 % = 10 000 ppm (S)
  double nonlinearity_per_dps = 0.0;          // n2 [1/(deg/s)]: adds n2 * w^2 deg/s
  double bias_temp_coeff_dps_per_degC = 0.0;  // c [deg/s per degC] of T - T_ref
  double scale_temp_coeff_per_degC =
      0.0;  // d [1/degC]: s grows by d (T - T_ref); 1e-6 = 1 ppm/degC
  // The nonlinear and environmental terms (see the top of this file), all 0 by default.
  std::array<double, 3> g_sensitivity_dps_per_g{};    // G_a [deg/s/g] on (f_x, f_y, f_z)
  std::array<double, 3> g2_sensitivity_dps_per_g2{};  // V_a [deg/s/g^2] on f_j^2 (rectification)
  double scale_asymmetry = 0.0;                       // k_a, fraction: (SF+ - SF-) / SF
  double cubic_per_dps2 = 0.0;                        // n3_a [1/(deg/s)^2]: adds n3 w^3 deg/s
  double bias_temp_quadratic_dps_per_degC2 = 0.0;     // c2_a [deg/s/degC^2] of (T - T_ref)^2
  double bias_temp_cubic_dps_per_degC3 = 0.0;         // c3_a [deg/s/degC^3] of (T - T_ref)^3
  double thermal_hysteresis_dps = 0.0;                // H_a [deg/s]: half the warm/cool gap
  double bias_temp_rate_dps_per_degC_per_min = 0.0;   // r_a [deg/s per degC/min] of Tdot

  // True when any of the nonlinear and environmental terms is not 0.
  [[nodiscard]] bool has_nonlinear_terms() const;
};

// The nonlinear and environmental terms by name, to enable them one at a time (tests, the
// accuracy test's "each error alone"): g_sensitivity (G), g2_sensitivity (V), scale_asymmetry
// (k), cubic (n3), bias_temp_curve (c2 and c3), thermal_hysteresis (H), bias_temp_rate (r).
enum class NonlinearTerm {
  g_sensitivity,
  g2_sensitivity,
  scale_asymmetry,
  cubic,
  bias_temp_curve,
  thermal_hysteresis,
  bias_temp_rate,
};
inline constexpr std::array<NonlinearTerm, 7> kNonlinearTerms = {
    NonlinearTerm::g_sensitivity, NonlinearTerm::g2_sensitivity,  NonlinearTerm::scale_asymmetry,
    NonlinearTerm::cubic,         NonlinearTerm::bias_temp_curve, NonlinearTerm::thermal_hysteresis,
    NonlinearTerm::bias_temp_rate};
[[nodiscard]] std::string_view nonlinear_term_name(NonlinearTerm term);
// The term called `name` (as above), or an Error naming `where` and the known names.
[[nodiscard]] Expected<NonlinearTerm> parse_nonlinear_term(std::string_view name,
                                                           std::string_view where);

// The accelerometer beside the gyro (the IMU presets): its reading is the true specific force
// plus white noise of standard deviation noise_density_g_per_sqrt_hz sqrt(bandwidth_hz) per
// sample (the datasheet's density over its bandwidth; bandwidth capped at fs / 2), from its own
// sub-stream per axis. No bias, scale or range: the simulated reading stands for a calibrated
// accelerometer. present false: recordings have no acc columns.
struct AccelerometerParams {
  bool present = false;
  double noise_density_g_per_sqrt_hz = 0.0;  // >= 0
  double bandwidth_hz = 0.0;                 // >= 0
};

// A 3x3 matrix, row-major: m[row][column], rows and columns in the order x, y, z.
using Matrix3 = std::array<std::array<double, 3>, 3>;

// Shape of the flicker-like bias-instability process (shared by all axes).
struct BiasInstabilityShape {
  int processes = 4;                       // P in [1, 8] (3-5 advised)
  double min_correlation_time_s = 1.0;     // > 0
  double max_correlation_time_s = 1000.0;  // >= min; equal to min only when processes == 1
};

// Temperature of the sensor, t from the start of the recording (or of a plan segment):
// - ramp_degC_per_min == 0: a first-order (exponential) approach from start to final,
//   T(t) = final + (start - final) exp(-t / time_constant_s): power-on self-heating, settling at
//   final = start + the self-heating offset. Constant when start == final.
// - ramp_degC_per_min > 0: a thermal chamber's linear ramp from start to final at that rate,
//   final held after (final - start) / rate minutes; time_constant_s is then unused.
// T before t = 0 is start.
struct TemperatureProfile {
  double start_degC = 25.0;
  double final_degC = 25.0;
  double time_constant_s = 600.0;  // > 0
  double ramp_degC_per_min = 0.0;  // >= 0; 0 = exponential

  [[nodiscard]] static TemperatureProfile constant(double degC) { return {degC, degC}; }
  [[nodiscard]] static TemperatureProfile self_heating(double start_degC, double rise_degC,
                                                       double time_constant_s) {
    return {start_degC, start_degC + rise_degC, time_constant_s};
  }
  [[nodiscard]] static TemperatureProfile chamber_ramp(double from_degC, double to_degC,
                                                       double degC_per_min) {
    return {from_degC, to_degC, 600.0, degC_per_min};
  }
  [[nodiscard]] double at(double t_s) const;
  // The time after which T holds final: the ramp's length, 5 time constants of a warm-up
  // (within 0.7 % of the step), 0 when constant.
  [[nodiscard]] double settled_after_s() const;
  // Errors name the field ("start_degC", "time_constant_s", ...) without a prefix.
  [[nodiscard]] Status validate() const;
};

struct GyroErrorParams {
  AxisErrorParams x;
  AxisErrorParams y;
  AxisErrorParams z;   // used when has_z
  bool has_z = false;  // a three-axis gyro: z is generated and recorded
  // M: misalignment[a][j], a != j, the fraction of the true rate about axis j sensed by axis a;
  // the diagonal must be 0 (the scale errors are AxisErrorParams::scale_factor_error).
  Matrix3 misalignment{};
  BiasInstabilityShape bias_instability;
  TemperatureProfile temperature;
  double reference_temp_degC = 25.0;  // T_ref: the temperature at which bias == bias_dps
  SensorBandwidth bandwidth;          // the sensor's low-pass; none by default
  // The hysteresis state's temperature scale W (> 0) and the rate-of-change filter's time
  // constant (>= 0; see the top of this file); used only by the terms H and r.
  double thermal_hysteresis_width_degC = 2.0;
  double temperature_rate_time_constant_s = 2.0;
  AccelerometerParams accelerometer;

  // True when any axis present has a nonlinear or environmental term.
  [[nodiscard]] bool has_nonlinear_terms() const;
};

// `params` with every nonlinear and environmental term of every axis set to 0 (the linear gyro
// the model before issue 27 simulated), or with only the given terms kept.
[[nodiscard]] GyroErrorParams without_nonlinear_terms(const GyroErrorParams& params);
[[nodiscard]] GyroErrorParams with_nonlinear_terms_only(const GyroErrorParams& params,
                                                        std::span<const NonlinearTerm> kept);

// Checks every field: finite; Q, N, B, K non-negative; scale_factor_error > -1; the bandwidth's
// order 1 or 2 and its cutoff 0 or > 0 (the bound by the sample rate is checked by create()); the
// misalignment's diagonal 0, and its z row and column 0 without has_z; the shape and the
// temperature time constant as documented. The z axis is checked only with has_z. The error's
// `where` names the field, e.g. "y.arw_dps_per_sqrt_hz", "misalignment[0][2]".
[[nodiscard]] Status validate(const GyroErrorParams& params);

// A = I + S + M, the matrix the true rate vector is sensed through (see the top of this file).
[[nodiscard]] Matrix3 sensing_matrix(const GyroErrorParams& params);

// The common standard deviation (deg/s) of each Gauss-Markov process of the bias-instability
// sum for coefficient B (deg/s): the scaling described at the top of this file.
[[nodiscard]] double bias_instability_process_std_dps(double bias_instability_dps,
                                                      const BiasInstabilityShape& shape);
// The P correlation times (s) of that sum, log-spaced from min to max.
[[nodiscard]] std::vector<double> bias_instability_correlation_times_s(
    const BiasInstabilityShape& shape);

// What the sensor undergoes at one sample: the true rates about x, y, z [deg/s], the sensor
// temperature [degC] and the specific force in the sensor frame [g] (see the top of the file).
struct SensorTruth {
  std::array<double, 3> rate_dps{};
  double temp_degC = 25.0;
  std::array<double, 3> specific_force_g{};
};

struct GyroSample {
  double raw_x_dps = 0.0;
  double raw_y_dps = 0.0;
  double raw_z_dps = 0.0;  // 0 without has_z
  double temp_degC = 0.0;
  // The floor of each axis (see the top of this file); 0 for z without has_z.
  double floor_x_dps = 0.0;
  double floor_y_dps = 0.0;
  double floor_z_dps = 0.0;
  // The accelerometer's reading [g] (AccelerometerParams), 0 without an accelerometer.
  std::array<double, 3> acc_g{};
};

// Generates raw samples of one simulated gyro. Owns all its state (random sources, processes,
// quantiser, sample counter); not thread-safe; each instance is deterministic from its seed.
// Every noise term of every axis draws from its own sub-stream (derive_seed), so turning a
// term on or off leaves the other terms' realisations unchanged, and adding z leaves those of
// x and y unchanged.
class GyroErrorGenerator {
 public:
  // Error when validate(params) fails or sample_rate_hz is not finite and > 0. A bandwidth whose
  // cutoff is at or above sample_rate_hz / 2 is left out (no filter: the sampled signal's band
  // ends below it; the presets' figures are for their 2 kHz), so a preset runs at any rate.
  [[nodiscard]] static Expected<GyroErrorGenerator> create(const GyroErrorParams& params,
                                                           double sample_rate_hz,
                                                           std::uint64_t seed);

  // The raw output of sample k (k = number of earlier calls, at t = k / fs) when the true
  // rates about x, y and z are true_x_dps, true_y_dps, true_z_dps (deg/s), then advances to
  // k + 1. A two-axis gyro ignores true_z_dps (its M has no z column).
  [[nodiscard]] GyroSample next(double true_x_dps, double true_y_dps, double true_z_dps = 0.0);
  // The same at the sensor temperature temp_degC instead of params().temperature.at(t): for
  // temperatures the caller drives (a plan's segments).
  [[nodiscard]] GyroSample next_with_temperature(double true_x_dps, double true_y_dps,
                                                 double true_z_dps, double temp_degC);
  // The same with the specific force (next() and next_with_temperature() give the sensor none:
  // f = 0, which with G and V zero changes nothing).
  [[nodiscard]] GyroSample next_with(const SensorTruth& truth);

  [[nodiscard]] std::uint64_t samples_generated() const { return sample_index_; }
  // Time of the next sample, k / fs.
  [[nodiscard]] double time_s() const;
  [[nodiscard]] double sample_rate_hz() const { return sample_rate_hz_; }
  [[nodiscard]] const GyroErrorParams& params() const { return params_; }

 private:
  struct AxisState {
    AxisState(const AxisErrorParams& p, const BiasInstabilityShape& shape,
              const LowPassFilter& filter, double sample_rate_hz, std::uint64_t seed,
              std::uint64_t axis);

    NormalSource white;
    NormalSource random_walk;
    NormalSource flicker;
    double white_std_dps = 0.0;
    double random_walk_step_std_dps = 0.0;
    std::vector<double> gm_state_dps;
    std::vector<double> gm_decay;      // a = exp(-dt / T)
    std::vector<double> gm_drive_dps;  // sigma sqrt(1 - a^2)
    double random_walk_dps = 0.0;
    double quant_step_deg = 0.0;      // q, 0 = no quantisation
    double quant_residual_deg = 0.0;  // theta - (emitted quanta) * q, in [-q/2, q/2]
    LowPassFilter bandwidth;
    NormalSource accelerometer;  // drawn from only with an accelerometer
  };
  struct AxisOutput {
    double raw_dps;
    double floor_dps;
  };

  GyroErrorGenerator(const GyroErrorParams& params, const LowPassFilter& filter,
                     double sample_rate_hz, std::uint64_t seed);
  // cross_dps: sum_{j != a} M[a][j] w_j; truth: the specific force and the temperature.
  AxisOutput axis_output(const AxisErrorParams& p, AxisState& state, double true_dps,
                         double cross_dps, double t_s, const SensorTruth& truth);
  // The nonlinear and environmental terms' sum for axis p (see the top of this file).
  [[nodiscard]] double nonlinear_dps(const AxisErrorParams& p, double true_dps,
                                     const SensorTruth& truth) const;

  GyroErrorParams params_;
  double sample_rate_hz_;
  double dt_s_;
  std::uint64_t sample_index_ = 0;
  // The thermal states (see the top of this file).
  bool has_previous_temp_ = false;
  double previous_temp_degC_ = 0.0;
  double hysteresis_state_ = 0.0;        // h
  double temp_rate_degC_per_min_ = 0.0;  // Tdot, filtered
  double temp_rate_decay_ = 0.0;         // exp(-dt / tau), 0 without the filter
  double accelerometer_noise_std_g_ = 0.0;
  AxisState x_;
  AxisState y_;
  AxisState z_;  // its sub-streams are drawn from only with has_z
};

}  // namespace gyrogate::calib
