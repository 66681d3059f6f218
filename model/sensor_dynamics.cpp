#include "model/sensor_dynamics.hpp"

#include <cmath>
#include <numbers>
#include <string>

#include "base/number_text.hpp"

namespace gyrogate::model {

Biquad lowpass_biquad(int order, double cutoff_per_sample) {
  Biquad q;
  if (order != 1 && order != 2) return q;
  const double k = std::tan(std::numbers::pi * cutoff_per_sample);
  if (order == 1) {
    q.b0 = k / (1.0 + k);
    q.b1 = q.b0;
    q.a1 = (k - 1.0) / (k + 1.0);
    return q;
  }
  const double norm = 1.0 / (1.0 + std::numbers::sqrt2 * k + k * k);
  q.b0 = k * k * norm;
  q.b1 = 2.0 * q.b0;
  q.b2 = q.b0;
  q.a1 = 2.0 * (k * k - 1.0) * norm;
  q.a2 = (1.0 - std::numbers::sqrt2 * k + k * k) * norm;
  return q;
}

std::complex<double> frequency_response(const Biquad& q, double cycles_per_sample) {
  const std::complex<double> z1 = std::polar(1.0, -2.0 * std::numbers::pi * cycles_per_sample);
  const std::complex<double> z2 = z1 * z1;
  return (q.b0 + q.b1 * z1 + q.b2 * z2) / (1.0 + q.a1 * z1 + q.a2 * z2);
}

namespace {

std::vector<double> response(const Biquad& q, int samples, bool step) {
  std::vector<double> y(static_cast<std::size_t>(std::max(samples, 0)));
  double x1 = 0.0, x2 = 0.0, y1 = 0.0, y2 = 0.0;
  for (std::size_t n = 0; n < y.size(); ++n) {
    const double x = step || n == 0 ? 1.0 : 0.0;
    y[n] = q.b0 * x + q.b1 * x1 + q.b2 * x2 - q.a1 * y1 - q.a2 * y2;
    x2 = x1;
    x1 = x;
    y2 = y1;
    y1 = y[n];
  }
  return y;
}

}  // namespace

std::vector<double> impulse_response(const Biquad& q, int samples) {
  return response(q, samples, false);
}

std::vector<double> step_response(const Biquad& q, int samples) {
  return response(q, samples, true);
}

Status SensorDynamics::validate() const {
  if (order != 0 && order != 1 && order != 2) {
    return Error{"order", "must be 0 (none), 1 or 2, got " + std::to_string(order)};
  }
  if (order == 0) {
    if (cutoff_hz != 0.0 || sample_rate_hz != 0.0) {
      return Error{"cutoff_hz", "must be 0 with order 0 (no sensor dynamics)"};
    }
    return Done{};
  }
  if (!std::isfinite(sample_rate_hz) || sample_rate_hz <= 0.0) {
    return Error{"sample_rate_hz",
                 "must be finite and > 0, got " + shortest_number_text(sample_rate_hz)};
  }
  if (!std::isfinite(cutoff_hz) || cutoff_hz <= 0.0 || cutoff_hz >= 0.5 * sample_rate_hz) {
    return Error{"cutoff_hz", "must be in (0, " + shortest_number_text(0.5 * sample_rate_hz) +
                                  ") Hz (below half the sample rate), got " +
                                  shortest_number_text(cutoff_hz)};
  }
  return Done{};
}

}  // namespace gyrogate::model
