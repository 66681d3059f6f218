#include "model/training/lead_response.hpp"

#include <algorithm>
#include <cmath>
#include <complex>
#include <numbers>

namespace gyrogate::model::training {

namespace {

constexpr double kSettleBand = 0.02;

std::complex<double> fir_response(std::span<const double> c, double cycles_per_sample) {
  std::complex<double> sum = 0.0;
  for (std::size_t k = 0; k < c.size(); ++k) {
    sum += c[k] *
           std::polar(1.0, -2.0 * std::numbers::pi * cycles_per_sample * static_cast<double>(k));
  }
  return sum;
}

double db(double magnitude) { return 20.0 * std::log10(std::max(magnitude, 1e-300)); }

// Samples after which a step response of this sensor is within 1e-9 of 1 (capped).
int settle_samples(const Biquad& q) {
  const std::vector<double> s = step_response(q, 20000);
  int last = 0;
  for (int n = 0; n < static_cast<int>(s.size()); ++n) {
    if (std::abs(s[static_cast<std::size_t>(n)] - 1.0) > 1e-9) last = n;
  }
  return last + 1;
}

// The time [ms] at which s first reaches `level`, linearly interpolated between samples.
double crossing_ms(std::span<const double> s, double level, double rate_hz) {
  for (std::size_t n = 0; n < s.size(); ++n) {
    if (s[n] >= level) {
      if (n == 0) return 0.0;
      const double before = s[n - 1];
      const double frac = (level - before) / (s[n] - before);
      return 1000.0 * (static_cast<double>(n - 1) + frac) / rate_hz;
    }
  }
  return 1000.0 * static_cast<double>(s.size()) / rate_hz;
}

}  // namespace

StepMetrics step_metrics(std::span<const double> s, double rate_hz) {
  StepMetrics m;
  if (s.empty()) return m;
  m.overshoot_percent = std::max(0.0, 100.0 * (*std::max_element(s.begin(), s.end()) - 1.0));
  m.rise_10_90_ms = crossing_ms(s, 0.9, rate_hz) - crossing_ms(s, 0.1, rate_hz);
  m.delay_ms = crossing_ms(s, 0.5, rate_hz);
  std::size_t last_out = 0;
  bool any_out = false;
  for (std::size_t n = 0; n < s.size(); ++n) {
    if (std::abs(s[n] - 1.0) > kSettleBand) {
      last_out = n;
      any_out = true;
    }
  }
  m.settling_ms = any_out ? 1000.0 * static_cast<double>(last_out + 1) / rate_hz : 0.0;
  return m;
}

std::vector<double> compensated_step(const SensorDynamics& sensor,
                                     std::span<const double> coefficients, int samples) {
  const std::vector<double> s = step_response(sensor.biquad(), samples);
  std::vector<double> out(s.size(), 0.0);
  for (std::size_t n = 0; n < s.size(); ++n) {
    for (std::size_t k = 0; k < coefficients.size() && k <= n; ++k) {
      out[n] += coefficients[k] * s[n - k];
    }
  }
  return out;
}

LeadResponse lead_response(const SensorDynamics& sensor, std::span<const double> coefficients,
                           const ResponseContracts& contracts) {
  LeadResponse r;
  const double fs = sensor.none() ? 1.0 : sensor.sample_rate_hz;
  const Biquad q = sensor.biquad();
  const int length = settle_samples(q) + static_cast<int>(coefficients.size()) + 8;
  const std::vector<double> raw_step = step_response(q, length);
  const std::vector<double> comp_step = compensated_step(sensor, coefficients, length);
  r.raw = step_metrics(raw_step, fs);
  r.compensated = step_metrics(comp_step, fs);
  // Group delay at DC: the first moment of the impulse response (the step's differences).
  double raw_moment = 0.0, comp_moment = 0.0;
  for (int n = 1; n < length; ++n) {
    const auto i = static_cast<std::size_t>(n);
    raw_moment += n * (raw_step[i] - raw_step[i - 1]);
    comp_moment += n * (comp_step[i] - comp_step[i - 1]);
  }
  r.raw_group_delay_ms = 1000.0 * raw_moment / fs;
  r.compensated_group_delay_ms = 1000.0 * comp_moment / fs;
  const auto lag_samples = [&](std::complex<double> h, double f_hz) {
    return -std::arg(h) / (2.0 * std::numbers::pi * f_hz / fs);
  };
  if (10.0 < 0.5 * fs) {
    const std::complex<double> s10 = frequency_response(q, 10.0 / fs);
    r.raw_lag_10hz_samples = lag_samples(s10, 10.0);
    r.compensated_lag_10hz_samples = lag_samples(s10 * fir_response(coefficients, 10.0 / fs), 10.0);
  }
  constexpr std::array<double, 3> kVibrationHz{60.0, 120.0, 200.0};
  for (std::size_t i = 0; i < kVibrationHz.size(); ++i) {
    const double f = kVibrationHz[i];
    if (f >= 0.5 * fs) continue;
    const std::complex<double> s = frequency_response(q, f / fs);
    r.vibration[i] = {f, db(std::abs(s)), db(std::abs(s * fir_response(coefficients, f / fs)))};
  }
  // A dense grid up to Nyquist: the largest gain, the flat band, the error ratio.
  constexpr int kGrid = 4096;
  bool flat = true;
  r.max_gain_db = 0.0;  // at DC: the coefficients sum to 1
  r.max_gain_at_hz = 0.0;
  for (int i = 1; i <= kGrid; ++i) {
    const double f = 0.5 * i / kGrid;  // cycles per sample
    const std::complex<double> s = frequency_response(q, f);
    const std::complex<double> c = s * fir_response(coefficients, f);
    const double g = db(std::abs(c));
    if (g > r.max_gain_db) {
      r.max_gain_db = g;
      r.max_gain_at_hz = f * fs;
    }
    if (flat && std::abs(g) <= contracts.max_gain_db) {
      r.flat_bandwidth_hz = f * fs;
    } else {
      flat = false;
    }
    const double raw_error = std::abs(s - 1.0);
    if (i < kGrid && raw_error > 1e-12) {
      r.max_error_ratio = std::max(r.max_error_ratio, std::abs(c - 1.0) / raw_error);
    }
  }
  r.meets_contracts =
      r.max_gain_db <= contracts.max_gain_db + 1e-9 &&
      r.max_error_ratio <= contracts.max_error_over_raw + 1e-3 &&
      r.compensated.overshoot_percent <=
          r.raw.overshoot_percent + contracts.overshoot_margin_points + 1e-9 &&
      r.compensated.settling_ms <= r.raw.settling_ms + 1000.0 * contracts.settling_margin_s + 1e-9;
  return r;
}

std::vector<BodePoint> bode(const SensorDynamics& sensor, std::span<const double> coefficients,
                            int points) {
  std::vector<BodePoint> out;
  const double fs = sensor.none() ? 1.0 : sensor.sample_rate_hz;
  const Biquad q = sensor.biquad();
  const double lo = std::log(0.0005), hi = std::log(0.5);
  for (int i = 0; i < points; ++i) {
    const double f = std::exp(lo + (hi - lo) * i / std::max(points - 1, 1));
    const std::complex<double> s = frequency_response(q, f);
    const std::complex<double> l = fir_response(coefficients, f);
    out.push_back({f * fs, db(std::abs(s)), db(std::abs(l)), db(std::abs(s * l))});
  }
  return out;
}

}  // namespace gyrogate::model::training
