#include "calib/sim/specific_force.hpp"

#include <cmath>
#include <numbers>
#include <string>

#include "base/number_text.hpp"

namespace gyrogate::calib {
namespace {

constexpr double kRadPerDeg = std::numbers::pi / 180.0;

Vector3 cross(const Vector3& a, const Vector3& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}

double norm(const Vector3& a) { return std::sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]); }

bool finite(const Vector3& a) {
  return std::isfinite(a[0]) && std::isfinite(a[1]) && std::isfinite(a[2]);
}

// v rotated by angle_rad about the unit vector k (Rodrigues).
Vector3 rotate(const Vector3& v, const Vector3& k, double angle_rad) {
  const double c = std::cos(angle_rad);
  const double s = std::sin(angle_rad);
  const Vector3 kxv = cross(k, v);
  const double kv = k[0] * v[0] + k[1] * v[1] + k[2] * v[2];
  Vector3 out;
  for (std::size_t i = 0; i < 3; ++i) out[i] = v[i] * c + kxv[i] * s + k[i] * kv * (1.0 - c);
  return out;
}

Error bad(const std::string& field, const std::string& rule) { return Error{field, rule}; }

}  // namespace

Vector3 TableTilt::up() const {
  const double length = norm(axis);
  if (angle_deg == 0.0 || length == 0.0) return {0.0, 0.0, 1.0};
  const Vector3 k = {axis[0] / length, axis[1] / length, axis[2] / length};
  Vector3 u = rotate({0.0, 0.0, 1.0}, k, -angle_deg * kRadPerDeg);
  // Exact zeros for the right angles (cos 90 deg is 6e-17).
  for (double& c : u) {
    if (std::abs(c) < 1e-15) c = 0.0;
  }
  return u;
}

Status TableTilt::validate() const {
  if (!finite(axis) || norm(axis) == 0.0) {
    return bad("axis", "must be three finite numbers, not all 0");
  }
  if (!std::isfinite(angle_deg)) return bad("angle_deg", "must be finite");
  return Done{};
}

Vector3 LinearVibration::at(double t_s) const {
  if (amplitude_g == 0.0) return {0.0, 0.0, 0.0};
  const double length = norm(direction);
  const double a =
      amplitude_g * std::sin(2.0 * std::numbers::pi * frequency_hz * t_s + phase_rad) / length;
  return {a * direction[0], a * direction[1], a * direction[2]};
}

Status LinearVibration::validate() const {
  if (!std::isfinite(amplitude_g) || amplitude_g < 0.0) {
    return bad("amplitude_g", "must be finite and >= 0, got " + shortest_number_text(amplitude_g));
  }
  if (!std::isfinite(frequency_hz) || frequency_hz < 0.0) {
    return bad("frequency_hz",
               "must be finite and >= 0, got " + shortest_number_text(frequency_hz));
  }
  if (!std::isfinite(phase_rad)) return bad("phase_rad", "must be finite");
  if (!finite(direction) || (amplitude_g > 0.0 && norm(direction) == 0.0)) {
    return bad("direction", "must be three finite numbers, not all 0");
  }
  return Done{};
}

Vector3 rotation_specific_force_g(const Vector3& rate_dps, const Vector3& rate_derivative_dps2,
                                  const Vector3& offset_m) {
  if (offset_m[0] == 0.0 && offset_m[1] == 0.0 && offset_m[2] == 0.0) return {0.0, 0.0, 0.0};
  Vector3 w, dw;
  for (std::size_t i = 0; i < 3; ++i) {
    w[i] = rate_dps[i] * kRadPerDeg;
    dw[i] = rate_derivative_dps2[i] * kRadPerDeg;
  }
  const Vector3 centripetal = cross(w, cross(w, offset_m));
  const Vector3 tangential = cross(dw, offset_m);
  return {(centripetal[0] + tangential[0]) / kStandardGravity,
          (centripetal[1] + tangential[1]) / kStandardGravity,
          (centripetal[2] + tangential[2]) / kStandardGravity};
}

GravityDirection::GravityDirection(const Vector3& up) : up_(up) {}

void GravityDirection::reset(const Vector3& up) { up_ = up; }

void GravityDirection::advance(const Vector3& rate_dps, double dt_s) {
  const double rate = norm(rate_dps);
  if (rate == 0.0) return;
  const Vector3 k = {rate_dps[0] / rate, rate_dps[1] / rate, rate_dps[2] / rate};
  Vector3 u = rotate(up_, k, -rate * kRadPerDeg * dt_s);
  const double length = norm(u);
  for (double& c : u) c /= length;
  up_ = u;
}

}  // namespace gyrogate::calib
