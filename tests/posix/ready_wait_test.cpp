// Waiting for one of two descriptors: which one is readable, a timeout, a descriptor of -1.
#include "posix/ready_wait.hpp"

#include <gtest/gtest.h>

#include "posix/event_fd.hpp"

namespace gyrogate::posix {
namespace {

TEST(ReadyWaitTest, SaysWhichDescriptorIsReadable) {
  auto a = EventFd::create();
  auto b = EventFd::create();
  ASSERT_TRUE(a && b);
  Readiness r = wait_readable(a.value().fd(), b.value().fd(), 0);
  EXPECT_EQ(r.ready, 0);
  EXPECT_FALSE(r.first || r.second);
  b.value().signal();
  r = wait_readable(a.value().fd(), b.value().fd(), 10'000);  // returns at once: b is readable
  EXPECT_EQ(r.ready, 1);
  EXPECT_FALSE(r.first);
  EXPECT_TRUE(r.second);
  EXPECT_TRUE(readable_now(b.value().fd()));
  EXPECT_FALSE(readable_now(a.value().fd()));
  a.value().signal();
  r = wait_readable(a.value().fd(), -1, 10'000);
  EXPECT_EQ(r.ready, 1);
  EXPECT_TRUE(r.first);
  EXPECT_FALSE(r.second);
}

}  // namespace
}  // namespace gyrogate::posix
