// Golden-section search for the minimum of a unimodal function on [a, b]: the one copy the
// Kalman filter's tuning (calib/kalman_filter) and the sensor identification
// (model/training/sensor_identification) share. `f` is called once per new point, in the
// classic order (two interior points, then one per iteration); the callers that need the best
// point seen keep it themselves inside `f`. Stops after max_iterations or when the bracket is
// narrower than tolerance. Returns the final bracket. Pure; header only.
#pragma once

#include <cmath>
#include <utility>

namespace gyrogate {

template <class F>
std::pair<double, double> golden_section(F&& f, double a, double b, int max_iterations,
                                         double tolerance) {
  const double inv_phi = (std::sqrt(5.0) - 1.0) / 2.0;
  double c = b - inv_phi * (b - a);
  double d = a + inv_phi * (b - a);
  double fc = f(c);
  double fd = f(d);
  for (int it = 0; it < max_iterations && (b - a) > tolerance; ++it) {
    if (fc <= fd) {
      b = d;
      d = c;
      fd = fc;
      c = b - inv_phi * (b - a);
      fc = f(c);
    } else {
      a = c;
      c = d;
      fc = fd;
      d = a + inv_phi * (b - a);
      fd = f(d);
    }
  }
  return {a, b};
}

}  // namespace gyrogate
