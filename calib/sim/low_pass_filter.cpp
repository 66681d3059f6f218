#include "calib/sim/low_pass_filter.hpp"

#include <cmath>
#include <string>

#include "base/number_text.hpp"
#include "model/sensor_dynamics.hpp"

namespace gyrogate::calib {

Status LowPassFilter::validate(const SensorBandwidth& bandwidth, double sample_rate_hz) {
  if (!std::isfinite(sample_rate_hz) || sample_rate_hz <= 0.0) {
    return Error{"sample_rate_hz",
                 "must be finite and > 0, got " + shortest_number_text(sample_rate_hz)};
  }
  if (bandwidth.order != 1 && bandwidth.order != 2) {
    return Error{"bandwidth.order", "must be 1 or 2, got " + std::to_string(bandwidth.order)};
  }
  const double fc = bandwidth.cutoff_hz;
  if (fc == 0.0) return Done{};
  if (!std::isfinite(fc) || fc < 0.0 || fc >= 0.5 * sample_rate_hz) {
    return Error{"bandwidth.cutoff_hz",
                 "must be 0 (no filter) or in (0, " + shortest_number_text(0.5 * sample_rate_hz) +
                     ") Hz (below half the sample rate), got " + shortest_number_text(fc)};
  }
  return Done{};
}

Expected<LowPassFilter> LowPassFilter::create(const SensorBandwidth& bandwidth,
                                              double sample_rate_hz) {
  if (Status status = validate(bandwidth, sample_rate_hz); !status.ok()) return status.error();
  LowPassFilter filter;
  if (bandwidth.cutoff_hz == 0.0) return filter;
  filter.active_ = true;
  // The coefficients are computed in one place, the model's (the lead filter is designed against
  // the same discrete filter).
  const model::Biquad q =
      model::lowpass_biquad(bandwidth.order, bandwidth.cutoff_hz / sample_rate_hz);
  filter.b0_ = q.b0;
  filter.b1_ = q.b1;
  filter.b2_ = q.b2;
  filter.a1_ = q.a1;
  filter.a2_ = q.a2;
  return filter;
}

double LowPassFilter::next(double x) {
  if (!active_) return x;
  if (!started_) {
    x1_ = x2_ = y1_ = y2_ = x;
    started_ = true;
  }
  const double y = b0_ * x + b1_ * x1_ + b2_ * x2_ - a1_ * y1_ - a2_ * y2_;
  x2_ = x1_;
  x1_ = x;
  y2_ = y1_;
  y1_ = y;
  return y;
}

}  // namespace gyrogate::calib
