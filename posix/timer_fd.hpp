// A one-shot deadline as a readable event, for the gateway's control thread. That thread waits on
// epoll with no timeout; its deadlines (aux and heartbeat frames, the gyro-timeout check, fault
// hold, CAN retries, the end of a bias capture, the systemd watchdog) reach it as this timerfd's
// readiness (CLOCK_MONOTONIC, the clock of std::chrono::steady_clock on Linux), among its other
// descriptors (CAN socket, signalfd, control mailbox, the serial thread's wake-up), and are
// handled like them. The deadline is an absolute time
// (TFD_TIMER_ABSTIME): it stays armed across waits that other events end, and the control thread
// sets it again only when its earliest deadline moves earlier or after it fired. The serial
// thread does not use it (it waits in poll(), at most the serial port's read timeout).
//
// Ownership: move-only; owns the timerfd (closed once). Not thread-safe: one thread (the
// control thread) uses it.
// Errors: create() names the failed call; arm_at() and clear() cannot fail on a valid timerfd
// (their results are ignored).
#pragma once

#include <chrono>

#include "base/expected.hpp"
#include "posix/unique_fd.hpp"

namespace gyrogate::posix {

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

}  // namespace gyrogate::posix
