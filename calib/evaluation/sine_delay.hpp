// The lag of a method's output behind the reference on a sine run: each signal is fitted, by
// linear least squares at the known frequency f, to a sin(2 pi f t) + b cos(2 pi f t) + c; the
// delay is the phase difference over 2 pi f. For a pure delay this is its length; for a smooth
// filter at a frequency well inside its pass band it is its group delay there (a first-order
// low-pass of corner fc delays a sine of f << fc by about 1 / (2 pi fc)).
//
// Positive: the output lags. Reported in seconds and in sample periods. The phase difference is
// taken in (-pi, pi], so delays are known modulo one period of the sine (1 s at 1 Hz, 0.1 s at
// 10 Hz: far above any gyro's lag).
//
// Pure.
#pragma once

#include <optional>
#include <span>

namespace gyrogate::calib {

struct SineDelay {
  double delay_s = 0.0;
  double delay_samples = 0.0;
  double reference_amplitude = 0.0;  // sqrt(a^2 + b^2) of the reference
  double output_amplitude = 0.0;
};

// `reference` and `output` of equal length, sampled at `sample_rate_hz`, containing a sine of
// `frequency_hz` (more than one period). nullopt when the lengths differ, fewer than 3 samples,
// the frequency or the rate is not positive and finite, or the reference has no component at
// that frequency.
[[nodiscard]] std::optional<SineDelay> sine_delay(std::span<const double> reference,
                                                  std::span<const double> output,
                                                  double frequency_hz, double sample_rate_hz);

}  // namespace gyrogate::calib
