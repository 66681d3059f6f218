// When to send the service manager's "WATCHDOG=1" (posix/systemd_notify.hpp): every half of the
// unit's WatchdogSec=, and only while the serial thread is alive, i.e. its progress counter (one
// step per turn of its loop: each read() returns within kSerialReadTimeout_ds, each reopen wait
// within a second) moved since the last feed. A serial thread that hangs (in a driver, in a
// deadlock) stops the feeding and systemd restarts the unit after WatchdogSec=.
//
// Pure: the caller gives the clock and the counter. One thread (the control thread).
#pragma once

#include <chrono>
#include <cstdint>
#include <optional>

namespace gyrogate::gateway {

class WatchdogFeed {
 public:
  using Clock = std::chrono::steady_clock;

  // `interval`: WatchdogSec= (> 0). The first check is due half an interval after `start`.
  WatchdogFeed(std::chrono::microseconds interval, Clock::time_point start);

  // At `now` with the serial thread's progress counter: true when a feed is due now and the
  // counter moved since the previous feed (or since start). A due check moves the next one half
  // an interval on, fed or not.
  [[nodiscard]] bool check(Clock::time_point now, std::uint64_t serial_progress);

  [[nodiscard]] Clock::time_point next_check() const { return next_; }
  [[nodiscard]] std::uint64_t fed() const { return fed_; }
  [[nodiscard]] std::uint64_t withheld() const { return withheld_; }

 private:
  std::chrono::microseconds half_;
  Clock::time_point next_;
  std::optional<std::uint64_t> progress_at_feed_;
  std::uint64_t fed_ = 0;
  std::uint64_t withheld_ = 0;
};

}  // namespace gyrogate::gateway
