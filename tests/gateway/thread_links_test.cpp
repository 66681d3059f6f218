// The links between the gateway's threads: the eventfd wake-ups (one wake-up per control pass,
// however often the serial thread notifies), the stop request, and the CAN output's counting of
// frames it had no socket for.
#include "gateway/thread_links.hpp"

#include <poll.h>

#include <gtest/gtest.h>

namespace gyrogate::gateway {
namespace {

bool readable(int fd) {
  pollfd p{fd, POLLIN, 0};
  return ::poll(&p, 1, 0) == 1 && (p.revents & POLLIN) != 0;
}

ThreadLinks make_links() {
  auto control = posix::EventFd::create();
  auto serial = posix::EventFd::create();
  EXPECT_TRUE(control && serial);
  return ThreadLinks(2, 4, std::move(control).value(), std::move(serial).value());
}

TEST(ThreadLinksTest, EventFdIsReadableFromSignalUntilDrained) {
  auto e = posix::EventFd::create();
  ASSERT_TRUE(e);
  EXPECT_FALSE(readable(e.value().fd()));
  e.value().signal();
  e.value().signal();
  EXPECT_TRUE(readable(e.value().fd()));
  e.value().drain();
  EXPECT_FALSE(readable(e.value().fd()));
  e.value().drain();  // nothing to drain: no wait, no change
  EXPECT_FALSE(readable(e.value().fd()));
}

TEST(ThreadLinksTest, NotifyControlWakesOnceUntilTheControlThreadWoke) {
  ThreadLinks links = make_links();
  links.notify_control();
  EXPECT_TRUE(readable(links.control_wake.fd()));
  links.control_woken();
  EXPECT_FALSE(readable(links.control_wake.fd()));
  links.notify_control();
  links.notify_control();  // pending already: no second write
  links.control_woken();
  EXPECT_FALSE(readable(links.control_wake.fd()));
  links.notify_control();  // the next pass is woken again
  EXPECT_TRUE(readable(links.control_wake.fd()));
}

TEST(ThreadLinksTest, StopRequestWakesTheSerialThread) {
  ThreadLinks links = make_links();
  EXPECT_FALSE(links.serial_stop_requested());
  links.stop_serial();
  EXPECT_TRUE(links.serial_stop_requested());
  EXPECT_TRUE(readable(links.serial_wake.fd()));
}

TEST(ThreadLinksTest, CanOutputCountsFramesWithoutASocketAsDropped) {
  CanOutput out;
  const protocol::CanFrameBytes frame{};
  EXPECT_FALSE(out.send(nullptr, frame));  // nothing new for the control thread to look at
  const std::array<protocol::CanFrameBytes, 2> two{};
  EXPECT_FALSE(out.send_batch(nullptr, two));
  EXPECT_EQ(out.dropped(), 3U);
  EXPECT_EQ(out.sent(), 0U);
  EXPECT_EQ(out.queue_full(), 0U);
  EXPECT_EQ(out.send_errors(), 0U);
  EXPECT_FALSE(out.down());
  out.set_down();
  EXPECT_TRUE(out.down());
  out.reset();
  EXPECT_EQ(out.dropped(), 0U);
}

}  // namespace
}  // namespace gyrogate::gateway
