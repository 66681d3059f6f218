// posix/descriptor_io.hpp on a real pseudo-terminal: bytes written into the master arrive in the
// slave's queue, where poll and FIONREAD see them.
#include "posix/descriptor_io.hpp"

#include <array>
#include <cerrno>
#include <chrono>
#include <cstdint>

#include <gtest/gtest.h>

#include "posix/pty_pair.hpp"
#include "posix/raw_tty.hpp"

namespace {

using namespace gyrogate::posix;
using std::chrono::milliseconds;

TEST(DescriptorIo, WrittenBytesAreSeenWaitingOnTheOtherSide) {
  auto pair = PtyPair::open();
  ASSERT_TRUE(pair.ok()) << pair.error().message();
  auto slave = open_tty_for_watching(pair.value().slave_path());
  ASSERT_TRUE(slave.ok()) << slave.error().message();

  const PollOutcome empty = poll_one(slave.value().get(), POLLIN, milliseconds{0});
  EXPECT_EQ(empty.ready, 0);
  const std::array<std::uint8_t, 5> bytes = {1, 2, 3, 4, 5};
  const WriteOutcome w = write_some(pair.value().master_fd(), bytes);
  EXPECT_EQ(w.error, 0);
  EXPECT_EQ(w.bytes, bytes.size());
  const PollOutcome ready = poll_one(slave.value().get(), POLLIN, milliseconds{10'000});
  ASSERT_EQ(ready.ready, 1);
  EXPECT_NE(ready.revents & POLLIN, 0);
  const PendingOutcome pending = pending_input(slave.value().get());
  EXPECT_EQ(pending.error, 0);
  EXPECT_GE(pending.bytes, 1);
  EXPECT_LE(pending.bytes, 5);
  pause_for(milliseconds{1});
}

TEST(DescriptorIo, ErrorsCarryTheirErrno) {
  const std::array<std::uint8_t, 1> byte = {0};
  EXPECT_EQ(write_some(-1, byte).error, EBADF);
  EXPECT_EQ(pending_input(-1).error, EBADF);
  EXPECT_EQ(drain_output(-1), EBADF);
}

}  // namespace
