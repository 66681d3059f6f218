// A token bucket for log lines that can repeat at the frame rate (a CAN send error per frame, a
// recording that keeps dropping samples): at most `burst` lines at once and `per_second` lines a
// second on average; the lines refused meanwhile are counted and reported once, by the next line
// allowed ("suppressed K similar messages").
//
// Pure: no clock (callers pass `now`), no I/O, no thread. Not thread-safe: one per caller (the
// gateway's control thread owns its throttles).
#pragma once

#include <chrono>
#include <cstdint>

namespace gyrogate::gateway {

class LogThrottle {
 public:
  using Clock = std::chrono::steady_clock;

  // `per_second` > 0, `burst` >= 1.
  explicit LogThrottle(double per_second = 5.0, double burst = 5.0)
      : per_second_(per_second), burst_(burst), tokens_(burst) {}

  // The decision for one line that would be logged now.
  struct Decision {
    bool log = false;              // log the line
    std::uint64_t suppressed = 0;  // when log: lines refused since the previous logged one
  };
  [[nodiscard]] Decision allow(Clock::time_point now);

  // Lines refused since the last one allowed (what the next allowed line will report).
  [[nodiscard]] std::uint64_t pending_suppressed() const { return suppressed_; }

 private:
  double per_second_;
  double burst_;
  double tokens_;
  bool started_ = false;
  Clock::time_point last_{};
  std::uint64_t suppressed_ = 0;
};

}  // namespace gyrogate::gateway
