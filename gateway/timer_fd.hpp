// A one-shot deadline as a readable event: the gateway's control thread waits on epoll with no timeout of
// its own and this timerfd (CLOCK_MONOTONIC, the clock of std::chrono::steady_clock on Linux)
// among the descriptors. epoll_wait with a timeout arms and cancels a kernel timer on every call
// (2000 times a second at the gyro's rate); the timerfd stays armed across many waits and is only
// set again when the deadline moves earlier or after it fired.
//
// Ownership: move-only; owns the timerfd (closed once). Not thread-safe.
// Errors: create() names the failed call; arm_at() and clear() cannot fail on a valid timerfd
// (their results are ignored).
#pragma once

#include <chrono>

#include "posix/unique_fd.hpp"
#include "base/expected.hpp"

namespace gyrogate::gateway {

class TimerFd {
 public:
  using Clock = std::chrono::steady_clock;

  // A non-blocking, close-on-exec timerfd, disarmed.
  [[nodiscard]] static Expected<TimerFd> create();

  // Becomes readable at `deadline` (at once when it has passed); replaces any earlier setting
  // and clears an expiry that was not read yet.
  void arm_at(Clock::time_point deadline) noexcept;
  // Consumes the expiry (the descriptor is not readable afterwards until armed again).
  void clear() noexcept;

  [[nodiscard]] int fd() const noexcept { return fd_.get(); }

 private:
  explicit TimerFd(posix::UniqueFd fd) : fd_(std::move(fd)) {}
  posix::UniqueFd fd_;
};

}  // namespace gyrogate::gateway
