// A gyro's own low-pass (its bandwidth) as a discrete filter, the dynamics the lead filter
// (model/lead_filter.hpp) is designed against:
//   order 0:  none (unit response at every frequency)
//   order 1:  H(s) = wc / (s + wc)
//   order 2:  H(s) = wc^2 / (s^2 + sqrt(2) wc s + wc^2)   (Butterworth)
// discretised by the bilinear transform with the cutoff pre-warped: -3 dB exactly at cutoff_hz,
// unit gain at DC, zeros at the Nyquist frequency. This is the one place that computes these
// coefficients: the simulator's sensor (calib/low_pass_filter) and the training's identification
// (model/training/sensor_identification) both use lowpass_biquad().
// Pure functions of values; nothing allocates but impulse/step responses.
#pragma once

#include <complex>
#include <vector>

#include "base/expected.hpp"

namespace gyrogate::model {

// y[n] = b0 x[n] + b1 x[n-1] + b2 x[n-2] - a1 y[n-1] - a2 y[n-2]
struct Biquad {
  double b0 = 1.0, b1 = 0.0, b2 = 0.0, a1 = 0.0, a2 = 0.0;
};

// order 0 (the identity), 1 or 2; cutoff_per_sample = cutoff_hz / sample_rate_hz in (0, 0.5)
// (ignored for order 0). Callers check the ranges (SensorDynamics::validate).
[[nodiscard]] Biquad lowpass_biquad(int order, double cutoff_per_sample);

// H(e^{j 2 pi f}) at f cycles per sample.
[[nodiscard]] std::complex<double> frequency_response(const Biquad& filter,
                                                      double cycles_per_sample);

// The first `samples` values of the impulse response (input 1 at n = 0, else 0) and of the step
// response (input 1 from n = 0 on, 0 before).
[[nodiscard]] std::vector<double> impulse_response(const Biquad& filter, int samples);
[[nodiscard]] std::vector<double> step_response(const Biquad& filter, int samples);

struct SensorDynamics {
  int order = 0;                // 0: none identified, 1 or 2
  double cutoff_hz = 0.0;       // -3 dB frequency, in (0, sample_rate_hz / 2) when order > 0
  double sample_rate_hz = 0.0;  // the rate the model was trained at, > 0 when order > 0

  [[nodiscard]] bool none() const { return order == 0; }
  [[nodiscard]] Biquad biquad() const {
    return order == 0 ? Biquad{} : lowpass_biquad(order, cutoff_hz / sample_rate_hz);
  }
  // Order 0, 1 or 2; for order > 0 both values finite, the rate > 0 and the cutoff in
  // (0, rate / 2); for order 0 both 0. Errors name the field ("order", "cutoff_hz", ...).
  [[nodiscard]] Status validate() const;

  friend bool operator==(const SensorDynamics&, const SensorDynamics&) = default;
};

}  // namespace gyrogate::model
