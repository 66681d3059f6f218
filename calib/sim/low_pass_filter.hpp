// A sensor's bandwidth as a discrete low-pass filter: first order, or second-order Butterworth,
// with its -3 dB frequency at cutoff_hz, discretised by the bilinear transform with the cutoff
// pre-warped, so the discrete filter is -3 dB exactly at cutoff_hz and its phase at f is that
// of the analog prototype at the warped frequency (fs / pi) tan(pi f / fs):
//   order 1:  H(s) = wc / (s + wc)                    phase -atan(f / fc), group delay at DC
//                                                     1 / (2 pi fc)
//   order 2:  H(s) = wc^2 / (s^2 + sqrt(2) wc s + wc^2)  group delay at DC sqrt(2) / (2 pi fc)
// The filter starts in the steady state of its first input (as a sensor that was powered long
// before the first sample), so a constant input passes unchanged from sample 0. Unit DC gain.
// Pure value type, no allocation; not thread-safe (one instance per stream).
#pragma once

#include "base/expected.hpp"

namespace gyrogate::calib {

struct SensorBandwidth {
  double cutoff_hz = 0.0;  // -3 dB frequency; 0 = no filter (infinite bandwidth)
  int order = 2;           // 1 or 2
};

class LowPassFilter {
 public:
  // A pass-through (cutoff 0).
  LowPassFilter() = default;

  // Error (where "bandwidth.cutoff_hz" or "bandwidth.order") unless cutoff_hz is 0 or finite in
  // (0, sample_rate_hz / 2), order is 1 or 2, and sample_rate_hz is finite and > 0.
  [[nodiscard]] static Expected<LowPassFilter> create(const SensorBandwidth& bandwidth,
                                                      double sample_rate_hz);
  // The checks of create() alone.
  [[nodiscard]] static Status validate(const SensorBandwidth& bandwidth, double sample_rate_hz);

  // The output for input x (the next sample); a pass-through returns x itself.
  [[nodiscard]] double next(double x);

  [[nodiscard]] bool pass_through() const { return !active_; }

 private:
  bool active_ = false;
  bool started_ = false;
  double b0_ = 1.0, b1_ = 0.0, b2_ = 0.0, a1_ = 0.0, a2_ = 0.0;
  double x1_ = 0.0, x2_ = 0.0, y1_ = 0.0, y2_ = 0.0;
};

}  // namespace gyrogate::calib
