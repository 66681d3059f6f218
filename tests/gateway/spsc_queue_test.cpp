// The single-producer, single-consumer queue of the gateway's hand-overs: order, exactly once,
// full means refused (the caller keeps its value), and the two threads at once (the build preset
// "tsan" runs SpscQueueUnderConcurrency under ThreadSanitizer).
#include "gateway/spsc_queue.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <cstdint>
#include <memory>
#include <thread>

namespace gyrogate::gateway {
namespace {

TEST(SpscQueue, HoldsItsCapacityInOrderAndRefusesMoreKeepingTheValue) {
  SpscQueue<std::unique_ptr<int>> q(3);
  EXPECT_EQ(q.capacity(), 3U);
  for (int i = 0; i < 3; ++i) {
    auto v = std::make_unique<int>(i);
    EXPECT_TRUE(q.try_push(v));
    EXPECT_EQ(v, nullptr);
  }
  auto extra = std::make_unique<int>(99);
  EXPECT_FALSE(q.try_push(extra));
  ASSERT_NE(extra, nullptr);  // refused: still the caller's
  EXPECT_EQ(*extra, 99);
  EXPECT_EQ(q.size_approx(), 3U);
  std::unique_ptr<int> out;
  for (int i = 0; i < 3; ++i) {
    ASSERT_TRUE(q.try_pop(out));
    EXPECT_EQ(*out, i);
  }
  EXPECT_FALSE(q.try_pop(out));
  EXPECT_EQ(q.size_approx(), 0U);
}

// A command and its return: the pattern of the gateway (prepared object there, the replaced one
// back), many times round a small ring.
TEST(SpscQueueUnderConcurrency, EveryValueArrivesOnceInOrderAndComesBack) {
  constexpr std::uint64_t kValues = 20'000;
  constexpr std::uint64_t kSlots = 64;
  SpscQueue<std::unique_ptr<std::uint64_t>> there(kSlots), back(kSlots);
  std::atomic<bool> failed{false};
  std::thread consumer([&] {
    std::uint64_t expected = 0;
    std::unique_ptr<std::uint64_t> v;
    while (expected < kValues) {
      if (!there.try_pop(v)) {
        std::this_thread::yield();
        continue;
      }
      if (*v != expected) failed = true;
      ++expected;
      while (!back.try_push(v)) std::this_thread::yield();
    }
  });
  std::uint64_t sent = 0, returned = 0, sum_back = 0;
  std::unique_ptr<std::uint64_t> r;
  while (returned < kValues) {
    bool progress = false;
    while (sent < kValues && sent - returned < kSlots) {  // never more in flight than fit back
      auto v = std::make_unique<std::uint64_t>(sent);
      if (!there.try_push(v)) break;
      ++sent;
      progress = true;
    }
    while (back.try_pop(r)) {
      sum_back += *r;
      ++returned;
      progress = true;
    }
    if (!progress) std::this_thread::yield();  // a loaded machine: let the consumer run
  }
  consumer.join();
  EXPECT_FALSE(failed);
  EXPECT_EQ(sum_back, kValues * (kValues - 1) / 2);
}

}  // namespace
}  // namespace gyrogate::gateway
