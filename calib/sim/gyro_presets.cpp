#include "calib/sim/gyro_presets.hpp"

#include <array>
#include <cmath>
#include <string>

namespace gyrogate::calib {
namespace {

constexpr std::array<std::string_view, 3> kPresetNames = {"paper", "stim300", "mpu6000"};

// The STIM300's nonlinear and environmental terms (calib/sim/gyro_error_model.hpp, issue 27) and
// its accelerometer. Sources and bounds:
// - g-sensitivity G: the Sensonor FAQ (sensonor.com, "functional differences from STIM202 to
//   STIM210") gives the STIM210 gyro's linear acceleration effect as 10 deg/h per g (18 for the
//   STIM202); the STIM300 carries the same gyro technology, so each entry stays inside 10 deg/h/g
//   = 2.8e-3 deg/s/g: the largest 6 deg/h/g (1.7e-3), the others 1..3 deg/h/g.
// - g^2-sensitivity (vibration rectification) V: not given as a coefficient; assumed 0.5 deg/h
//   per g^2 on the axis' own direction (1.4e-4 deg/s/g^2), 0.2 deg/h/g^2 on the others.
// - Scale asymmetry k and cubic n3: inside the datasheet's non-linearity of 25 ppm of the rate at
//   +-200 deg/s (5e-3 deg/s), of which the quadratic n2 above uses (2/3) n2 200^2 = 4e-3:
//   k / 2 |w| deviates from its best-fit line over +-200 by at most k/2 100, n3 w^3 by 0.4 n3
//   200^3; k = 8 ppm (4e-4 deg/s) and n3 = -1.5e-10 /(deg/s)^2 (compression, 4.8e-4 deg/s).
// - Bias over temperature as a curve: "bias over static temperature" 5 deg/h over -40..85 degC
//   bounds the curve; c2 = 1e-7 deg/s/degC^2 (0.36 deg/h at 25 +- 20 degC, 1.3 deg/h at 85 degC).
// - Thermal hysteresis H: not specified; assumed 0.3 deg/h (8.3e-5 deg/s), inside the 5 deg/h.
// - Rate of temperature change r: the FAQ gives the STIM210's "bias error over temperature
//   gradients" as 10 deg/h rms; read as 10 deg/h per degC/min at most (our reading: the gradient
//   the figure is measured at is not given), r = 4 deg/h per degC/min (1.1e-3 deg/s).
// - Accelerometer (the 0x91/0x93 datagrams): the 10 g variant's velocity random walk 0.07
//   m/s/sqrt(h) (datasheet TS1524), a density of 0.07 / 60 / 9.80665 = 1.19e-4 g/sqrt(Hz), over
//   the 262 Hz low-pass: 1.9 mg per sample.
void add_stim300_nonlinear_terms(GyroErrorParams& p) {
  const double deg_per_h = dps_from_deg_per_h(1.0);
  p.x.g_sensitivity_dps_per_g = {6.0 * deg_per_h, -2.0 * deg_per_h, 1.0 * deg_per_h};
  p.y.g_sensitivity_dps_per_g = {1.5 * deg_per_h, 5.0 * deg_per_h, -3.0 * deg_per_h};
  p.z.g_sensitivity_dps_per_g = {-1.0 * deg_per_h, 2.0 * deg_per_h, 4.0 * deg_per_h};
  p.x.g2_sensitivity_dps_per_g2 = {0.5 * deg_per_h, 0.2 * deg_per_h, 0.2 * deg_per_h};
  p.y.g2_sensitivity_dps_per_g2 = {0.2 * deg_per_h, 0.5 * deg_per_h, 0.2 * deg_per_h};
  p.z.g2_sensitivity_dps_per_g2 = {0.2 * deg_per_h, 0.2 * deg_per_h, 0.5 * deg_per_h};
  for (AxisErrorParams* axis : {&p.x, &p.y, &p.z}) {
    axis->scale_asymmetry = 8e-6;
    axis->cubic_per_dps2 = -1.5e-10;
    axis->bias_temp_quadratic_dps_per_degC2 = 1e-7;
    axis->thermal_hysteresis_dps = 0.3 * deg_per_h;
    axis->bias_temp_rate_dps_per_degC_per_min = 4.0 * deg_per_h;
  }
  p.y.scale_asymmetry = -6e-6;
  p.y.bias_temp_quadratic_dps_per_degC2 = -0.8e-7;
  p.accelerometer = AccelerometerParams{true, 0.07 / 60.0 / 9.80665, 262.0};
}

// The MPU-6000's nonlinear and environmental terms and its accelerometer. Sources and bounds:
// - g-sensitivity G: product specification PS-MPU-6000A-00 rev 3.4, section 6.1, "linear
//   acceleration sensitivity" 0.1 deg/s/g (typical): the largest entry of each axis 0.1, the
//   others smaller and of either sign.
// - g^2-sensitivity V: not in the datasheet; assumed 0.02 deg/s/g^2 on the axis' own direction,
//   0.01 on the others (with 2 g rms of vibration, 0.08 deg/s: of the order of G's effect of
//   1 g, as the rectification of consumer MEMS gyros is reported to be).
// - Scale asymmetry k and cubic n3: inside the non-linearity of 0.2 % of full scale (0.5 deg/s
//   over +-250 deg/s), of which the quadratic n2 above uses (2/3) n2 250^2 = 0.33 deg/s:
//   k = 0.1 % (k/2 125 = 0.06 deg/s) and n3 = -1e-8 /(deg/s)^2 (compression near full scale,
//   0.4 n3 250^3 = 0.06 deg/s).
// - Bias over temperature as a curve: the ZRO variation of +-20 deg/s over -40..85 degC bounds
//   it: c2 = 3e-4 deg/s/degC^2 and c3 = 1e-5 deg/s/degC^3 (0.2 deg/s at 25 +- 20 degC besides
//   the linear 0.4 deg/s; 3.2 deg/s at 85 degC: inside the bound with the linear 1.2).
// - Thermal hysteresis H: not in the datasheet; assumed 0.05 deg/s (a 0.1 deg/s gap between
//   warming and cooling, inside the ZRO variation), over W = 2 degC: hysteresis of the null
//   output over temperature is reported for InvenSense gyros of this generation (the ITG-3200
//   tests of PW-Sat2/Gyroscopes-Tests-AVR).
// - Rate of temperature change r: not in the datasheet; assumed 0.003 deg/s per degC/min (0.24
//   deg/s at the calibration ramp's 80 degC/min, 0.003 at a chamber's 1 degC/min).
// - Accelerometer: section 6.2, power spectral density 400 ug/sqrt(Hz), over the 260 Hz of
//   DLPF_CFG = 0: 6.4 mg per sample; the range is taken wide enough (AFS_SEL = 2, +-8 g) for the
//   scenarios' accelerations (no saturation is modelled).
void add_mpu6000_nonlinear_terms(GyroErrorParams& p) {
  p.x.g_sensitivity_dps_per_g = {0.1, -0.04, 0.06};
  p.y.g_sensitivity_dps_per_g = {0.03, 0.09, -0.05};
  p.z.g_sensitivity_dps_per_g = {-0.05, 0.02, 0.08};
  p.x.g2_sensitivity_dps_per_g2 = {0.02, 0.01, 0.01};
  p.y.g2_sensitivity_dps_per_g2 = {0.01, 0.02, -0.01};
  p.z.g2_sensitivity_dps_per_g2 = {0.01, 0.01, 0.02};
  p.x.scale_asymmetry = 1e-3;
  p.y.scale_asymmetry = -0.8e-3;
  p.z.scale_asymmetry = 0.6e-3;
  for (AxisErrorParams* axis : {&p.x, &p.y, &p.z}) {
    axis->cubic_per_dps2 = -1e-8;
    axis->thermal_hysteresis_dps = 0.05;
    axis->bias_temp_rate_dps_per_degC_per_min = 0.003;
  }
  p.x.bias_temp_quadratic_dps_per_degC2 = 3e-4;
  p.y.bias_temp_quadratic_dps_per_degC2 = -2e-4;
  p.z.bias_temp_quadratic_dps_per_degC2 = 2.5e-4;
  p.x.bias_temp_cubic_dps_per_degC3 = 1e-5;
  p.y.bias_temp_cubic_dps_per_degC3 = -0.6e-5;
  p.z.bias_temp_cubic_dps_per_degC3 = 0.0;
  p.y.thermal_hysteresis_dps = -0.04;
  p.z.bias_temp_rate_dps_per_degC_per_min = -0.002;
  p.accelerometer = AccelerometerParams{true, 400e-6, 260.0};
}

// Sensonor STIM300 (tactical-grade MEMS IMU, three gyro axes), datasheet TS1524 figures:
//   angular random walk 0.15 deg/sqrt(h), bias instability 0.5 deg/h (Allan minimum, IEEE 952),
//   bias range +-250 deg/h, scale-factor accuracy +-500 ppm, non-linearity 25 ppm of the rate
//   at +-200 deg/s, gyro sensor misalignment 1 mrad, bias over static temperature 5 deg/h.
// Values below are one plausible unit within those bounds:
//   bias 0.02 / -0.015 / 0.01 deg/s = 72 / -54 / 36 deg/h (inside +-250 deg/h); scale error
//   +300 / -200 / +150 ppm (inside +-500);
//   non-linearity: 25 ppm of 200 deg/s is 5e-3 deg/s; a quadratic n2 w^2 deviates from its
//   best-fit line over +-200 deg/s by at most (2/3) n2 200^2, so n2 <= 1.9e-7 /(deg/s): 1.5e-7;
//   misalignment M (rows: the sensing axis x, y, z; columns: the rate's axis), each off-diagonal
//   entry inside 1 mrad (the datasheet's one figure, read as a bound per axis pair):
//     [ 0       0.8e-3  -0.4e-3 ]
//     [-0.6e-3  0        0.5e-3 ]
//     [ 0.3e-3 -0.7e-3   0      ]
//   (x from y 0.8 mrad and y from x -0.6 mrad as in the two-axis model before z);
//   temperature: 5 deg/h over -40..85 degC read as ~0.08 deg/h per degC (2.2e-5 deg/s/degC),
//   our interpretation, not a datasheet coefficient; the unit is factory-compensated over
//   -40..85 degC and its +-500 ppm scale-factor accuracy holds over that range, so the scale
//   factor's temperature coefficient is at most 1000 ppm / 125 degC = 8 ppm/degC: +2 / -1.5 / +1
//   ppm/degC (our reading of that bound; the datasheet gives no coefficient);
//   bandwidth: the gyro low-pass's -3 dB frequency is configurable (16 .. 262 Hz), 262 Hz the
//   datasheet's default (the Sensonor FAQ's Allan tests use 131 Hz); the filter's order is not
//   given: modelled as second-order Butterworth at 262 Hz;
//   quantisation: the incremental-angle output has 2^-21 deg per LSB (field-facts.md), Q = q /
//   sqrt(12).
// Rate random walk and rate ramp are not specified by the datasheet: left at zero.
// The warm-up 25 -> 30 degC with a 15 min time constant is an assumption (self-heating).
GyroErrorParams stim300() {
  GyroErrorParams p;
  p.has_z = true;
  for (AxisErrorParams* axis : {&p.x, &p.y, &p.z}) {
    axis->arw_dps_per_sqrt_hz = arw_dps_per_sqrt_hz_from_deg_per_sqrt_h(0.15);
    axis->bias_instability_dps = dps_from_deg_per_h(0.5);
    axis->quantisation_deg = std::ldexp(1.0, -21) / std::sqrt(12.0);
    axis->nonlinearity_per_dps = 1.5e-7;
    axis->bias_temp_coeff_dps_per_degC = dps_from_deg_per_h(0.08);
  }
  p.x.scale_temp_coeff_per_degC = 2e-6;
  p.y.scale_temp_coeff_per_degC = -1.5e-6;
  p.z.scale_temp_coeff_per_degC = 1e-6;
  p.bandwidth = SensorBandwidth{262.0, 2};
  p.x.bias_dps = 0.02;
  p.y.bias_dps = -0.015;
  p.z.bias_dps = 0.01;
  p.x.scale_factor_error = 300e-6;
  p.y.scale_factor_error = -200e-6;
  p.z.scale_factor_error = 150e-6;
  p.misalignment = {{{0.0, 0.8e-3, -0.4e-3}, {-0.6e-3, 0.0, 0.5e-3}, {0.3e-3, -0.7e-3, 0.0}}};
  p.temperature = TemperatureProfile{25.0, 30.0, 900.0};
  p.reference_temp_degC = 25.0;
  add_stim300_nonlinear_terms(p);
  return p;
}

// InvenSense MPU-6000 (consumer MEMS, three gyro axes), product specification PS-MPU-6000A-00
// rev 3.4, section 6.1, gyro at FS_SEL = 0 (+-250 deg/s, 131 LSB/(deg/s)):
//   rate noise spectral density 0.005 deg/s/sqrt(Hz) = 0.3 deg/sqrt(h) (the ARW N);
//   initial zero-rate output tolerance +-20 deg/s; ZRO variation -40..85 degC +-20 deg/s;
//   sensitivity tolerance +-3 %; sensitivity scale factor variation over temperature +-2 %;
//   non-linearity 0.2 % (best-fit straight line); cross-axis sensitivity +-2 %; low-pass filter
//   programmable 5 .. 256 Hz (DLPF_CFG; register map RM-MPU-6000A: DLPF_CFG = 0 gives the
//   gyro 256 Hz with a 0.98 ms delay).
// Bias instability ~4.6 deg/h: the order that published Allan analyses of this part report
// (the datasheet gives none).
// Values below are one plausible unit within those bounds:
//   bias 0.8 / -0.5 / 0.3 deg/s; scale error +1.2 % / -0.8 % / +0.5 %; non-linearity: 0.2 % of
//   250 deg/s is 0.5 deg/s, so n2 <= 0.5 / ((2/3) 250^2) = 1.2e-5 /(deg/s): 8e-6;
//   cross-axis sensitivity M (rows: the sensing axis x, y, z; columns: the rate's axis), each
//   off-diagonal entry inside the +-2 % bound:
//     [ 0      0.01    0.005 ]
//     [-0.007  0       0.012 ]
//     [-0.015  0.009   0     ]
//   (x from y +1 % and y from x -0.7 % as in the two-axis model before z);
//   temperature coefficient 0.02 deg/s/degC (the ZRO bound allows up to 20 / 62.5 = 0.32);
//   scale-factor temperature coefficient +100 / -60 / +80 ppm/degC (the +-2 % over -40..85 degC
//   allows up to 2 % / 62.5 degC = 320 ppm/degC from 25 degC);
//   bandwidth: DLPF_CFG = 0, 256 Hz, modelled as second-order Butterworth (its group delay at
//   low frequency, sqrt(2) / (2 pi 256 Hz) = 0.88 ms, is close to the register map's 0.98 ms);
//   quantisation: rate LSB 1/131 deg/s at 2 kHz, Q = (1/131) / 2000 / sqrt(12) deg.
// Rate random walk and rate ramp are not specified by the datasheet: left at zero.
// The warm-up 25 -> 35 degC with a 10 min time constant is an assumption (self-heating).
GyroErrorParams mpu6000() {
  GyroErrorParams p;
  p.has_z = true;
  for (AxisErrorParams* axis : {&p.x, &p.y, &p.z}) {
    axis->arw_dps_per_sqrt_hz = 0.005;
    axis->bias_instability_dps = dps_from_deg_per_h(4.6);
    axis->quantisation_deg = quantisation_deg_from_rate_lsb(1.0 / 131.0, kDefaultSampleRateHz);
    axis->nonlinearity_per_dps = 8e-6;
    axis->bias_temp_coeff_dps_per_degC = 0.02;
  }
  p.x.scale_temp_coeff_per_degC = 100e-6;
  p.y.scale_temp_coeff_per_degC = -60e-6;
  p.z.scale_temp_coeff_per_degC = 80e-6;
  p.bandwidth = SensorBandwidth{256.0, 2};
  p.x.bias_dps = 0.8;
  p.y.bias_dps = -0.5;
  p.z.bias_dps = 0.3;
  p.x.scale_factor_error = 0.012;
  p.y.scale_factor_error = -0.008;
  p.z.scale_factor_error = 0.005;
  p.misalignment = {{{0.0, 0.01, 0.005}, {-0.007, 0.0, 0.012}, {-0.015, 0.009, 0.0}}};
  p.temperature = TemperatureProfile{25.0, 35.0, 600.0};
  p.reference_temp_degC = 25.0;
  add_mpu6000_nonlinear_terms(p);
  return p;
}

// The paper's experiment (SUMMARY.md, Table 1), error levels of the same order:
// - White noise. The improved ELM is a static map of the raw rate: it removes bias, scale
//   factor and non-linearity but not white noise, so its residual is about the white noise:
//   MAE 1.87e-3 and MSE 5.70e-6 (deg/s)^2 at 0 deg/s. For Gaussian noise MAE = 0.80 sigma and
//   MSE = sigma^2, both giving sigma ~ 2.4e-3 deg/s per sample at 2 kHz, i.e.
//   N = 2.4e-3 / sqrt(2000) = 5.4e-5 deg/s/sqrt(Hz).
// - Bias. At 0 deg/s the Kalman filter (which smooths noise but keeps the bias) has MAE
//   3.67e-3 deg/s: a bias of a few 1e-3 deg/s, here +3.5e-3 (x) and -2.5e-3 (y).
// - Scale factor and non-linearity. Baselines that only filter noise keep these errors:
//   Kalman / wavelet MAE 1.9e-2 / 3.3e-2 deg/s at -1 deg/s and 0.95 / 0.33 deg/s at -20 deg/s.
//   With scale error s, quadratic n2 and coupling m = M[x][y] or M[y][x] (both axes see the same
//   rate w in the constant-rate recordings) the error is b + (s + m) w + n2 w^2:
//     x: s = 2.5 %, n2 = -5e-4, m = 1e-3  ->  -0.023 deg/s at -1, -0.72 deg/s at -20;
//     y: s = 2.0 %, n2 = -6e-4, m = -1e-3 ->  -0.022 deg/s at -1, -0.62 deg/s at -20.
// - B, K, R: Table 3 (closed loop, before compensation), X and Y columns, converted with the
//   units as printed: B 9.91e-3 / 2.17e-2 deg/h, K 1.65e-1 / 3.61e-4 deg/h/sqrt(h), R 0.86 / 1.88
//   deg/h^2. They are far below the white noise over the recordings' seconds.
// - Quantisation: not usable from Table 3 (an angle coefficient printed in deg/h); assumed a
//   rate resolution of 2^-14 deg/s per LSB at 2 kHz (the 24-bit RS422 rate datagram of
//   field-facts.md), far below the noise.
// - Temperature: the paper's lab temperature, constant 25 degC, no temperature coefficient.
// - Bandwidth: none (the paper's model has no lag); its recordings stay those of before.
// - Range of use (the calibration scenarios): 25 deg/s, the paper's rates reach -20 deg/s.
GyroErrorParams paper() {
  GyroErrorParams p;
  const double white_std_dps = 2.4e-3;
  for (AxisErrorParams* axis : {&p.x, &p.y}) {
    axis->arw_dps_per_sqrt_hz = white_std_dps / std::sqrt(kDefaultSampleRateHz);
    axis->quantisation_deg =
        quantisation_deg_from_rate_lsb(std::ldexp(1.0, -14), kDefaultSampleRateHz);
  }
  p.x.bias_instability_dps = dps_from_deg_per_h(9.91e-3);
  p.y.bias_instability_dps = dps_from_deg_per_h(2.17e-2);
  p.x.rrw_dps_per_sqrt_s = rrw_dps_per_sqrt_s_from_deg_per_h_per_sqrt_h(1.65e-1);
  p.y.rrw_dps_per_sqrt_s = rrw_dps_per_sqrt_s_from_deg_per_h_per_sqrt_h(3.61e-4);
  p.x.rate_ramp_dps_per_s = ramp_dps_per_s_from_deg_per_h2(0.86);
  p.y.rate_ramp_dps_per_s = ramp_dps_per_s_from_deg_per_h2(1.88);
  p.x.bias_dps = 3.5e-3;
  p.y.bias_dps = -2.5e-3;
  p.x.scale_factor_error = 0.025;
  p.y.scale_factor_error = 0.020;
  p.x.nonlinearity_per_dps = -5e-4;
  p.y.nonlinearity_per_dps = -6e-4;
  p.misalignment[0][1] = 1e-3;  // m of x (from y), m of y (from x); a two-axis gyro
  p.misalignment[1][0] = -1e-3;
  p.temperature = TemperatureProfile{25.0, 25.0, 600.0};
  p.reference_temp_degC = 25.0;
  return p;
}

}  // namespace

std::span<const std::string_view> gyro_preset_names() { return kPresetNames; }

Expected<double> gyro_preset_range_of_use_dps(std::string_view name) {
  // stim300: input range +-400 deg/s, the non-linearity specified at +-200 deg/s: 200.
  // mpu6000: full scale +-250 deg/s at FS_SEL = 0: 160, so that 1.5 times it stays inside.
  // paper: 25 (its recordings reach -20 deg/s, its sweep -25).
  if (name == "paper") return 25.0;
  if (name == "stim300") return 200.0;
  if (name == "mpu6000") return 160.0;
  return gyro_preset(name).error();
}

Expected<GyroErrorParams> gyro_preset(std::string_view name) {
  if (name == "paper") return paper();
  if (name == "stim300") return stim300();
  if (name == "mpu6000") return mpu6000();
  std::string known;
  for (std::string_view preset : kPresetNames) {
    if (!known.empty()) known += ", ";
    known += preset;
  }
  return Error{"preset", "unknown gyro preset '" + std::string(name) + "'; known: " + known};
}

}  // namespace gyrogate::calib
