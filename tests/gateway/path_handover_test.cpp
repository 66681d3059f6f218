// The hand-over of data-path changes: at most `slots` in flight, a newer change merged into the
// pending one meanwhile, each command applied once and in order, and back to be destroyed.
#include "gateway/path_handover.hpp"

#include <gtest/gtest.h>

#include <vector>

namespace gyrogate::gateway {
namespace {

TEST(PathHandoverTest, CommandsArriveInOrderAndComeBack) {
  PathHandover h(4);
  EXPECT_FALSE(h.busy());
  h.pending().bias_start = 1;
  EXPECT_TRUE(h.busy());
  EXPECT_TRUE(h.push());
  h.pending().bias_start = 2;
  EXPECT_TRUE(h.push());
  EXPECT_FALSE(h.push());  // nothing pending
  std::vector<std::uint32_t> applied;
  h.apply_arrived([&applied](PathCommand& c) {
    applied.push_back(*c.bias_start);
    c.bias_start.reset();
  });
  EXPECT_EQ(applied, (std::vector<std::uint32_t>{1, 2}));
  EXPECT_TRUE(h.busy());  // back, not collected yet
  h.collect();
  EXPECT_FALSE(h.busy());
}

TEST(PathHandoverTest, AFullHandoverKeepsTheChangePendingAndMerged) {
  PathHandover h(1);
  h.pending().reset_counters = true;
  EXPECT_TRUE(h.push());
  h.pending().bias_stop = true;
  EXPECT_FALSE(h.push());             // the one slot is in flight
  h.pending().reset_counters = true;  // merged into the same pending command
  int calls = 0;
  h.apply_arrived([&calls](PathCommand& c) {
    ++calls;
    EXPECT_TRUE(c.reset_counters);
    EXPECT_FALSE(c.bias_stop);
  });
  EXPECT_EQ(calls, 1);
  EXPECT_TRUE(h.push());  // collects the returned one first
  h.apply_arrived([&calls](PathCommand& c) {
    ++calls;
    EXPECT_TRUE(c.reset_counters);
    EXPECT_TRUE(c.bias_stop);
  });
  EXPECT_EQ(calls, 2);
}

TEST(PathHandoverTest, TakePendingGivesTheCommandNeverSent) {
  PathHandover h(1);
  EXPECT_EQ(h.take_pending(), nullptr);
  h.pending().reset_counters = true;
  EXPECT_TRUE(h.push());
  h.pending().bias_start = 7;
  EXPECT_FALSE(h.push());
  const PathHandover::CommandPtr last = h.take_pending();
  ASSERT_NE(last, nullptr);
  EXPECT_EQ(last->bias_start, std::optional<std::uint32_t>(7));
  h.apply_arrived([](PathCommand&) {});
  h.collect();
  EXPECT_FALSE(h.busy());
}

}  // namespace
}  // namespace gyrogate::gateway
