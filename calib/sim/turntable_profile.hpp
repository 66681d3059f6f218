// Turntable (rate table) reference-rate profiles: pure functions rate_dps(t_s) of time.
//
// A RateProfile is an immutable value built from leaves and combinations:
//   constant(r)                      r
//   steps({{d0, r0}, {d1, r1}, ...}) r_i on [t_i, t_i + d_i) with t_0 = 0, t_{i+1} = t_i + d_i;
//                                    r0 before 0, the last rate held after the end
//   sine(A, f, offset, phase)        offset + A sin(2 pi f t + phase)
//   chirp(A, f0, f1, T, offset)      offset + A sin(phi(t)), a linear chirp from f0 to f1 over
//                                    [0, T]: phi(t) = 2 pi (f0 t + (f1 - f0) t^2 / (2 T));
//                                    after T it continues at f1 (phase-continuous), before 0
//                                    at f0
//   ramp(r0, r1, T)                  r0 + (r1 - r0) t / T on [0, T]; r0 before 0, r1 after T
//   sum({p, q, ...})                 p(t) + q(t) + ...
//   sequence({{d0, p}, {d1, q}, ..}) p(t - t_0) on [t_0, t_0 + d0), q(t - t_1) on the next
//                                    segment, ...: each segment sees its own local time from
//                                    0; before 0 the first segment, after the end the last
//                                    segment continues with its local time
// Rates in deg/s, times in s, frequencies in Hz, phases in rad.
//
// Factories do not check their arguments; validate() does (simulate() calls it), so a profile
// can be built from user input and then checked once, with an error naming the element.
// Copies share the immutable structure; rate_dps() is const and may be called from any
// number of threads at once.
#pragma once

#include <memory>
#include <utility>
#include <vector>

#include "base/expected.hpp"

namespace gyrogate::calib {

struct RateStep {
  double duration_s = 0.0;  // > 0
  double rate_dps = 0.0;
};

struct ProfileSegment;

class RateProfile {
 public:
  RateProfile();  // constant 0 deg/s

  [[nodiscard]] static RateProfile constant(double rate_dps);
  [[nodiscard]] static RateProfile steps(std::vector<RateStep> steps);
  [[nodiscard]] static RateProfile sine(double amplitude_dps, double frequency_hz,
                                        double offset_dps = 0.0, double phase_rad = 0.0);
  [[nodiscard]] static RateProfile chirp(double amplitude_dps, double start_frequency_hz,
                                         double end_frequency_hz, double duration_s,
                                         double offset_dps = 0.0);
  [[nodiscard]] static RateProfile ramp(double start_dps, double end_dps, double duration_s);
  [[nodiscard]] static RateProfile sum(std::vector<RateProfile> parts);
  [[nodiscard]] static RateProfile sequence(std::vector<ProfileSegment> segments);

  // The reference rate (deg/s) at time t_s (any finite t_s).
  [[nodiscard]] double rate_dps(double t_s) const;

  // The time after which the profile holds or continues its last behaviour: the total of
  // the steps or segments, T of a chirp or a ramp, the longest part of a sum; 0 for constant and
  // sine.
  [[nodiscard]] double duration_s() const;

  // Checks every element: finite values, durations > 0, frequencies >= 0, at least one step,
  // part or segment. The error's `where` is a path such as "sequence[2].sum[0].sine.frequency_hz".
  [[nodiscard]] Status validate() const;

  struct Node;  // implementation detail (turntable_profile.cpp)

 private:
  explicit RateProfile(std::shared_ptr<const Node> node) : node_(std::move(node)) {}
  std::shared_ptr<const Node> node_;
};

struct ProfileSegment {
  double duration_s = 0.0;  // > 0
  RateProfile profile;
};

// The true rate about each of the three axes (a three-axis rate table, or one table seen by
// every gyro axis: same()). z defaults to 0 deg/s; a two-axis gyro ignores it.
struct TurntableProfile {
  RateProfile x;
  RateProfile y;
  RateProfile z = RateProfile::constant(0.0);

  [[nodiscard]] static TurntableProfile same(const RateProfile& all) { return {all, all, all}; }
  [[nodiscard]] double rate_x_dps(double t_s) const { return x.rate_dps(t_s); }
  [[nodiscard]] double rate_y_dps(double t_s) const { return y.rate_dps(t_s); }
  [[nodiscard]] double rate_z_dps(double t_s) const { return z.rate_dps(t_s); }
  // Error from an axis' validate(), its `where` prefixed by "x.", "y." or "z.".
  [[nodiscard]] Status validate() const;
};

}  // namespace gyrogate::calib
