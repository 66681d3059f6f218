// The specific force a sensor on a rate table feels, in the sensor frame, in g (1 g =
// kStandardGravity): what an accelerometer reads, +1 g on an axis pointing up at rest (gravity's
// reaction; calib/sim/gyro_error_model.hpp SensorTruth::specific_force_g). Three parts:
//
//   f = u                                   gravity: u the world's up in the sensor frame
//     + (dw/dt x p + w x (w x p)) / g       the table's rotation with the sensor at p
//     + A sin(2 pi f_v t + phase) e         a shaker's linear vibration along e
//
// - u: the attitude. A sensor that is level with z up has u = (0, 0, 1); tilted by angle theta
//   about the sensor axis a (right hand) it has u = R(a, -theta) (0, 0, 1) (the world's up seen
//   from the rotated sensor): a tilt of +90 deg about x gives u = (0, 1, 0) (acc_y = +1 g), about
//   y u = (-1, 0, 0). While the table turns at w (the true rates about the sensor's axes, deg/s)
//   u turns the other way, du/dt = -w x u: integrated exactly per sample (a rotation by |w| dt
//   about w / |w|, the rate held over the sample) and renormalised.
// - p [m]: the sensor's offset from the table's centre of rotation (a centrifuge arm or an offset
//   mount), in the sensor frame; w in rad/s, dw/dt the rates' derivative. Turning about z at w
//   with p = (r, 0, 0) gives f_x = -w^2 r / g (the centripetal acceleration points from the
//   sensor to the axis) and f_y = +(dw/dt) r / g.
// - A [g] and f_v [Hz]: a shaker's sine (0 = none), e a unit vector in the sensor frame.
// Pure and deterministic.
#pragma once

#include <array>

#include "base/expected.hpp"

namespace gyrogate::calib {

inline constexpr double kStandardGravity = 9.80665;  // m/s^2 per g

using Vector3 = std::array<double, 3>;

// The sensor's attitude on a tilted table: a rotation by angle_deg about axis (sensor frame, any
// non-zero length) from level with z up.
struct TableTilt {
  Vector3 axis{1.0, 0.0, 0.0};
  double angle_deg = 0.0;

  // u, the world's up in the sensor frame (see the top of this file).
  [[nodiscard]] Vector3 up() const;
  // Errors name "axis" (finite, not zero) or "angle_deg" (finite).
  [[nodiscard]] Status validate() const;
};

struct LinearVibration {
  double amplitude_g = 0.0;   // A >= 0, 0 = none
  double frequency_hz = 0.0;  // >= 0
  double phase_rad = 0.0;
  Vector3 direction{0.0, 0.0, 1.0};  // e, normalised on use; not zero when amplitude_g > 0

  // The acceleration [g] at t_s along the normalised direction.
  [[nodiscard]] Vector3 at(double t_s) const;
  // Errors name "amplitude_g", "frequency_hz", "phase_rad" or "direction".
  [[nodiscard]] Status validate() const;
};

// w x (w x p) + dw/dt x p in g, for w [deg/s], dw/dt [deg/s^2] and p [m].
[[nodiscard]] Vector3 rotation_specific_force_g(const Vector3& rate_dps,
                                                const Vector3& rate_derivative_dps2,
                                                const Vector3& offset_m);

// The world's up in the sensor frame, turned by the table's rates sample by sample.
class GravityDirection {
 public:
  explicit GravityDirection(const Vector3& up = {0.0, 0.0, 1.0});

  [[nodiscard]] const Vector3& up() const { return up_; }
  void reset(const Vector3& up);
  // Turns u by -w dt (w in deg/s held over dt_s).
  void advance(const Vector3& rate_dps, double dt_s);

 private:
  Vector3 up_;
};

}  // namespace gyrogate::calib
