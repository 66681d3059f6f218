// The dynamic part of a gyro model (model/gyro_model.hpp): per axis a causal FIR filter on the
// raw rates that undoes most of the sensor's own low-pass lag before the linear stage sees them:
//
//   deconvolved_a[n] = sum_k coefficients[a][k] raw_a[n - k],     k in [0, taps)
//
// Why before the linear stage: a sensor filters what it senses (scale, misalignment, bias and all)
// and its noise is added after that (calib/gyro_error_model), so the inverse order, first undo
// the filter on each axis' raw output, then the memoryless stage, is the model's inverse; and the
// stage's temperature terms need no history.
// The coefficients are designed against the identified sensor under frequency- and step-response
// contracts (model/training/lead_response.hpp): the compensated chain never amplifies a frequency
// by more than 0.5 dB, follows a sine of any frequency at least as closely as the raw gyro, and
// overshoots a step by at most 2 points more than it.
// Contract: the coefficients of every axis sum to 1 (unit gain at DC): a constant rate passes
// unchanged, so the static calibration is the linear stage's alone. A filter of one tap is the
// identity (deconvolved = raw).
// apply() is pure, allocation-free and never throws.
#pragma once

#include <array>
#include <span>

#include "base/axes.hpp"
#include "base/expected.hpp"
#include "model/sensor_dynamics.hpp"

namespace gyrogate::model {

struct LeadFilter {
  static constexpr int kMaxAxes = static_cast<int>(gyrogate::kMaxAxes);  // base/axes.hpp, as an int
  static constexpr int kMaxTaps = 32;

  int axes = 1;  // in [1, 3]
  int taps = 1;  // in [1, 32]; 1: the identity
  // coefficients[a][k]: the weight of axis a's raw rate k samples ago [1].
  std::array<std::array<double, kMaxTaps>, kMaxAxes> coefficients{{{1.0}, {1.0}, {1.0}}};
  // sensor[a]: axis a's own low-pass as the training identified it, which the coefficients were
  // designed against (model/training/lead_filter_fit); order 0 when unknown. Not used by apply():
  // it lets a reader of the model judge the compensated response (Bode, step).
  std::array<SensorDynamics, kMaxAxes> sensor{};

  // The identity filter of n axes.
  [[nodiscard]] static LeadFilter identity(int axes);

  [[nodiscard]] bool is_identity() const { return taps == 1; }

  // history[t][a]: axis a's raw rate t samples ago [deg/s], at least `taps` rows. Entries from
  // `axes` on are 0.
  [[nodiscard]] std::array<double, kMaxAxes> apply(
      std::span<const std::array<double, kMaxAxes>> history) const noexcept;

  // axes and taps in range, every sensor valid (none beyond `axes`), every coefficient finite,
  // those beyond `taps` zero, the rows of the axes from `axes` on the identity's ({1, 0, ...}),
  // each used axis' coefficients summing to 1 within 1e-9. Errors name the field, e.g.
  // "coefficients[1]".
  [[nodiscard]] Status validate() const;

  friend bool operator==(const LeadFilter&, const LeadFilter&) = default;
};

}  // namespace gyrogate::model
