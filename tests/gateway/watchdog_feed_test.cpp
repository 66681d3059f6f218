#include "gateway/watchdog_feed.hpp"

#include <gtest/gtest.h>

namespace gyrogate::gateway {
namespace {

using namespace std::chrono_literals;
using Clock = WatchdogFeed::Clock;

TEST(WatchdogFeed, FeedsEveryHalfIntervalWhileTheSerialThreadMoves) {
  const Clock::time_point t0{};
  WatchdogFeed w(2s, t0);
  EXPECT_EQ(w.next_check(), t0 + 1s);
  EXPECT_FALSE(w.check(t0 + 999ms, 1));  // not due yet
  EXPECT_TRUE(w.check(t0 + 1s, 1));
  EXPECT_EQ(w.next_check(), t0 + 2s);
  EXPECT_TRUE(w.check(t0 + 2s, 5));
  EXPECT_TRUE(w.check(t0 + 3s, 9));
  EXPECT_EQ(w.fed(), 3U);
}

TEST(WatchdogFeed, WithholdsTheFeedWhileTheSerialThreadIsStuck) {
  const Clock::time_point t0{};
  WatchdogFeed w(2s, t0);
  EXPECT_TRUE(w.check(t0 + 1s, 7));
  EXPECT_FALSE(w.check(t0 + 2s, 7));  // no turn of the serial loop since the last feed
  EXPECT_FALSE(w.check(t0 + 3s, 7));
  EXPECT_EQ(w.withheld(), 2U);
  EXPECT_TRUE(w.check(t0 + 4s, 8));  // alive again
  EXPECT_EQ(w.fed(), 2U);
}

}  // namespace
}  // namespace gyrogate::gateway
