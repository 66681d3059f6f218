// When to try opening a device again after it failed to open or went away: exponential backoff.
//
// A pure policy: it never sleeps and never reads a clock. The caller passes "now" (from its own
// clock, std::chrono::steady_clock in the daemon, a fake in tests) and gets back when the next
// attempt is due, to use as its poll/epoll timeout.
//
// Schedule with the default options: the first attempt is due at once; after the n-th
// consecutive failure (n = 1, 2, ...) the next attempt is due initial_delay * 2^(n-1) later,
// capped at max_delay: 50, 100, 200, 400, 800, 1000, 1000, ... ms. A successful open resets the
// schedule, so the next failure (the device going away again) waits initial_delay again.
//
// Thread-safety: none; owned by the one thread that opens the device.
#pragma once

#include <chrono>
#include <cstdint>

#include "base/expected.hpp"

namespace gyrogate::gateway {

struct BackoffOptions {
  std::chrono::milliseconds initial_delay{50};  // > 0
  std::chrono::milliseconds max_delay{1000};    // >= initial_delay
  std::uint32_t multiplier = 2;                 // >= 1 (1: a constant delay)
};

class ReconnectBackoff {
 public:
  using Clock = std::chrono::steady_clock;
  using TimePoint = Clock::time_point;
  using Duration = std::chrono::nanoseconds;

  // Fails when an option is out of its range (the Error names the option, the value and the
  // bound).
  [[nodiscard]] static Expected<ReconnectBackoff> create(const BackoffOptions& options = {});

  // Records a failed attempt (or the device going away) at `now`; returns the delay until the
  // next attempt, which is then due at now + that delay.
  Duration on_failure(TimePoint now);
  // Records a successful open: the next on_failure() starts again at initial_delay.
  void on_success();

  // An attempt may be made at `now`: no failure is pending, or its delay has passed.
  [[nodiscard]] bool due(TimePoint now) const;
  // Time left until the next attempt is due at `now`; zero when due(now).
  [[nodiscard]] Duration time_until_due(TimePoint now) const;
  // The delay the next on_failure() will return.
  [[nodiscard]] Duration next_delay() const;
  // Failures since the last success (or since construction).
  [[nodiscard]] std::uint32_t consecutive_failures() const { return failures_; }

 private:
  explicit ReconnectBackoff(const BackoffOptions& options);

  Duration initial_;
  Duration max_;
  std::uint32_t multiplier_;
  Duration current_;  // what the next on_failure() returns
  std::uint32_t failures_ = 0;
  bool pending_ = false;  // a failure was recorded and no success since
  TimePoint next_attempt_{};
};

}  // namespace gyrogate::gateway
