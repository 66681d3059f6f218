#include "calib/evaluation/sine_delay.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <numbers>

namespace gyrogate::calib {

namespace {

struct Phasor {
  double sin_part = 0.0, cos_part = 0.0;
};

// Least squares of x(t) = a sin(wt) + b cos(wt) + c through the 3x3 normal equations.
Phasor fit(std::span<const double> x, double omega_per_sample) {
  Eigen::Matrix3d ata = Eigen::Matrix3d::Zero();
  Eigen::Vector3d aty = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double phase = omega_per_sample * static_cast<double>(i);
    const Eigen::Vector3d row(std::sin(phase), std::cos(phase), 1.0);
    ata += row * row.transpose();
    aty += row * x[i];
  }
  const Eigen::Vector3d p = ata.ldlt().solve(aty);
  return {p[0], p[1]};
}

}  // namespace

std::optional<SineDelay> sine_delay(std::span<const double> reference,
                                    std::span<const double> output, double frequency_hz,
                                    double sample_rate_hz) {
  if (reference.size() != output.size() || reference.size() < 3) return std::nullopt;
  if (!std::isfinite(frequency_hz) || !std::isfinite(sample_rate_hz) || frequency_hz <= 0.0 ||
      sample_rate_hz <= 0.0) {
    return std::nullopt;
  }
  const double omega = 2.0 * std::numbers::pi * frequency_hz / sample_rate_hz;
  const Phasor r = fit(reference, omega);
  const Phasor o = fit(output, omega);
  SineDelay d;
  d.reference_amplitude = std::hypot(r.sin_part, r.cos_part);
  d.output_amplitude = std::hypot(o.sin_part, o.cos_part);
  // "No component": below a millionth of the signal's own size (rounding, not a sine).
  const auto size_of = [](std::span<const double> x) {
    double m = 0.0;
    for (const double v : x) m = std::max(m, std::abs(v));
    return m;
  };
  if (!(d.reference_amplitude > 1e-6 * size_of(reference)) ||
      !(d.output_amplitude > 1e-6 * size_of(output))) {
    return std::nullopt;
  }
  // a sin + b cos = A sin(wt + phi), phi = atan2(b, a); a lag makes the output's phi smaller.
  double lag = std::atan2(r.cos_part, r.sin_part) - std::atan2(o.cos_part, o.sin_part);
  while (lag > std::numbers::pi) lag -= 2.0 * std::numbers::pi;
  while (lag <= -std::numbers::pi) lag += 2.0 * std::numbers::pi;
  d.delay_s = lag / (2.0 * std::numbers::pi * frequency_hz);
  d.delay_samples = d.delay_s * sample_rate_hz;
  return d;
}

}  // namespace gyrogate::calib
