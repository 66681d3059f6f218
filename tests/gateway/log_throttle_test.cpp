#include "gateway/log_throttle.hpp"

#include <gtest/gtest.h>

namespace gyrogate::gateway {
namespace {

using namespace std::chrono_literals;
using Clock = LogThrottle::Clock;

// A burst of 10 000 lines at one instant: `burst` of them are logged, the rest counted.
TEST(LogThrottle, ABurstGivesAtMostTheBurstThenCountsTheRest) {
  LogThrottle t(5.0, 5.0);
  const Clock::time_point now{};
  int logged = 0;
  for (int i = 0; i < 10'000; ++i) logged += t.allow(now).log;
  EXPECT_EQ(logged, 5);
  EXPECT_EQ(t.pending_suppressed(), 9'995U);
}

// The next line allowed reports how many were suppressed, once.
TEST(LogThrottle, TheNextLineAllowedCarriesTheSuppressedCount) {
  LogThrottle t(1.0, 1.0);
  const Clock::time_point t0{};
  EXPECT_TRUE(t.allow(t0).log);
  for (int i = 0; i < 41; ++i) EXPECT_FALSE(t.allow(t0 + 10ms).log);
  const auto d = t.allow(t0 + 1010ms);
  EXPECT_TRUE(d.log);
  EXPECT_EQ(d.suppressed, 41U);
  EXPECT_FALSE(t.allow(t0 + 1020ms).log);
  const auto next = t.allow(t0 + 2100ms);
  EXPECT_TRUE(next.log);
  EXPECT_EQ(next.suppressed, 1U);
}

// A line per frame at 2 kHz for 10 s (20 000 lines) gives at most burst + rate x 10 s lines.
TEST(LogThrottle, ALineEveryFrameIsBoundedByTheRate) {
  LogThrottle t(2.0, 2.0);
  const Clock::time_point t0{};
  int logged = 0;
  std::uint64_t reported = 0;
  for (int i = 0; i < 20'000; ++i) {
    const auto d = t.allow(t0 + std::chrono::microseconds(500 * i));
    logged += d.log;
    reported += d.suppressed;
  }
  EXPECT_LE(logged, 2 + 20 + 1);
  EXPECT_GE(logged, 20);
  EXPECT_EQ(reported + t.pending_suppressed() + static_cast<std::uint64_t>(logged), 20'000U);
}

// A clock that goes back (or the same instant) gives no tokens.
TEST(LogThrottle, TimeGoingBackGivesNoTokens) {
  LogThrottle t(1.0, 1.0);
  const Clock::time_point t0 = Clock::time_point{} + 10s;
  EXPECT_TRUE(t.allow(t0).log);
  EXPECT_FALSE(t.allow(t0 - 5s).log);
  EXPECT_FALSE(t.allow(t0).log);
  EXPECT_TRUE(t.allow(t0 + 1s).log);
}

}  // namespace
}  // namespace gyrogate::gateway
