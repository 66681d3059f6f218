#include "gateway/watchdog_feed.hpp"

#include <algorithm>

namespace gyrogate::gateway {

WatchdogFeed::WatchdogFeed(std::chrono::microseconds interval, Clock::time_point start)
    : half_(std::max(interval / 2, std::chrono::microseconds(1))), next_(start + half_) {}

bool WatchdogFeed::check(Clock::time_point now, std::uint64_t serial_progress) {
  if (now < next_) return false;
  next_ = now + half_;
  if (progress_at_feed_ && *progress_at_feed_ == serial_progress) {
    ++withheld_;
    return false;
  }
  progress_at_feed_ = serial_progress;
  ++fed_;
  return true;
}

}  // namespace gyrogate::gateway
