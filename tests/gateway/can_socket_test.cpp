// CanSocket on the host, without CAN: ownership of the descriptor, the errors of open(), and
// the send/receive plumbing over a datagram socketpair standing in for a CAN socket. The
// behaviour on a real CAN interface is checked in tests/integration/can_socket_test.cpp (vcan
// inside User-Mode Linux).
#include "gateway/can_socket.hpp"

#include <fcntl.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/socket.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <cstring>
#include <string>
#include <utility>

namespace gyrogate::gateway {
namespace {

using ::testing::HasSubstr;

bool fd_is_open(int fd) { return ::fcntl(fd, F_GETFD) != -1; }

// A connected pair of non-blocking datagram sockets: one frame per datagram, like CAN_RAW.
std::array<int, 2> datagram_pair() {
  std::array<int, 2> fds{-1, -1};
  EXPECT_EQ(::socketpair(AF_UNIX, SOCK_DGRAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0, fds.data()), 0)
      << std::strerror(errno);
  return fds;
}

TEST(CanSocketOwnership, MoveConstructionTransfersTheDescriptorAndClosesItOnce) {
  const auto fds = datagram_pair();
  ::close(fds[1]);
  const int fd = fds[0];
  {
    CanSocket outer = CanSocket::adopt(fd, "test0");
    EXPECT_EQ(outer.fd(), fd);
    EXPECT_TRUE(outer.is_open());
    {
      CanSocket inner(std::move(outer));
      EXPECT_EQ(inner.fd(), fd);
      EXPECT_EQ(inner.interface_name(), "test0");
      EXPECT_EQ(outer.fd(), -1);  // NOLINT(bugprone-use-after-move): the moved-from state
      EXPECT_FALSE(outer.is_open());
      EXPECT_TRUE(fd_is_open(fd));
    }
    // inner's destructor closed it; outer's destructor (below) must not close anything.
    EXPECT_FALSE(fd_is_open(fd));
    // A new descriptor may reuse the number: it must survive outer's destruction.
    const auto reuse = datagram_pair();
    EXPECT_EQ(reuse[0], fd);
    ::close(reuse[1]);
  }
  EXPECT_TRUE(fd_is_open(fd)) << "the moved-from socket closed a descriptor it no longer owned";
  ::close(fd);
}

TEST(CanSocketOwnership, MoveAssignmentClosesTheOldDescriptorAndTakesTheNewOne) {
  const auto a = datagram_pair();
  const auto b = datagram_pair();
  ::close(a[1]);
  ::close(b[1]);
  CanSocket target = CanSocket::adopt(a[0], "a");
  CanSocket source = CanSocket::adopt(b[0], "b", true);
  target = std::move(source);
  EXPECT_FALSE(fd_is_open(a[0]));
  EXPECT_TRUE(fd_is_open(b[0]));
  EXPECT_EQ(target.fd(), b[0]);
  EXPECT_EQ(target.interface_name(), "b");
  EXPECT_TRUE(target.can_fd());
  EXPECT_EQ(source.fd(), -1);  // NOLINT(bugprone-use-after-move)
  { CanSocket sink(std::move(target)); }
  EXPECT_FALSE(fd_is_open(b[0]));
}

TEST(CanSocketOwnership, AMovedFromSocketReportsEbadf) {
  const auto fds = datagram_pair();
  ::close(fds[1]);
  CanSocket a = CanSocket::adopt(fds[0], "x");
  CanSocket b(std::move(a));
  const can_frame frame{};
  const SendResult sent = a.send(frame);  // NOLINT(bugprone-use-after-move)
  EXPECT_EQ(sent.status, SendStatus::kError);
  EXPECT_EQ(sent.error_number, EBADF);
  can_frame in{};
  const ReceiveResult got = a.receive(in);
  EXPECT_EQ(got.status, ReceiveStatus::kError);
  EXPECT_EQ(got.error_number, EBADF);
}

TEST(CanSocketOpen, OnThisHostFailsNamingTheInterfaceAndTheReason) {
  // No host used for the build has an interface of this name. Whether the kernel has CAN or
  // not decides which of the two reasons applies; both must be said plainly.
  const Expected<CanSocket> socket = CanSocket::open("ggnosuch0");
  ASSERT_FALSE(socket.ok()) << "an interface named ggnosuch0 exists on this host?";
  const std::string message = socket.error().message();
  EXPECT_THAT(message, HasSubstr("ggnosuch0"));
  const bool no_can =
      message.find("socket(PF_CAN, SOCK_RAW, CAN_RAW) failed") != std::string::npos &&
      message.find("EAFNOSUPPORT") != std::string::npos &&
      message.find("this kernel has no CAN support") != std::string::npos;
  const bool no_interface = message.find("if_nametoindex failed") != std::string::npos &&
                            message.find("ENODEV") != std::string::npos &&
                            message.find("no network interface of that name") != std::string::npos;
  EXPECT_TRUE(no_can || no_interface) << message;
}

TEST(CanSocketOpen, RejectsNamesTheKernelCannotHoldBeforeAnySyscall) {
  const Expected<CanSocket> empty = CanSocket::open("");
  ASSERT_FALSE(empty.ok());
  EXPECT_THAT(empty.error().message(), HasSubstr("1 to 15 characters, this one has 0"));

  const Expected<CanSocket> too_long = CanSocket::open("vcan0123456789ab");  // 16 characters
  ASSERT_FALSE(too_long.ok());
  EXPECT_THAT(too_long.error().message(), HasSubstr("'vcan0123456789ab'"));
  EXPECT_THAT(too_long.error().message(), HasSubstr("this one has 16"));

  const Expected<CanSocket> slash = CanSocket::open("can/0");
  ASSERT_FALSE(slash.ok());
  EXPECT_THAT(slash.error().message(), HasSubstr("no '/'"));
}

TEST(CanSocketOpen, RejectsANegativeSendBufferBeforeAnySyscall) {
  CanSocketOptions options;
  options.send_buffer_bytes = -1;
  const Expected<CanSocket> socket = CanSocket::open("vcan0", options);
  ASSERT_FALSE(socket.ok());
  EXPECT_EQ(socket.error().message(),
            "CAN interface 'vcan0': send_buffer_bytes (-1) and receive_buffer_bytes (0) must "
            "be >= 0 (0: system default)");
}

TEST(CanSocketSendStatus, MapsErrnoToTheCallersDecision) {
  EXPECT_EQ(send_status_from_errno(0), SendStatus::kOk);
  EXPECT_EQ(send_status_from_errno(ENOBUFS), SendStatus::kQueueFull);
  EXPECT_EQ(send_status_from_errno(EAGAIN), SendStatus::kQueueFull);
  EXPECT_EQ(send_status_from_errno(EWOULDBLOCK), SendStatus::kQueueFull);
  EXPECT_EQ(send_status_from_errno(ENETDOWN), SendStatus::kInterfaceDown);
  EXPECT_EQ(send_status_from_errno(EINVAL), SendStatus::kError);
  EXPECT_EQ(send_status_from_errno(ENODEV), SendStatus::kError);
  EXPECT_EQ(send_status_from_errno(EMSGSIZE), SendStatus::kError);
}

TEST(CanSocketSendStatus, MessagesNameTheStatusAndTheErrno) {
  EXPECT_EQ((SendResult{SendStatus::kOk, 0}).message(), "ok");
  EXPECT_EQ((SendResult{SendStatus::kQueueFull, ENOBUFS}).message(),
            "queue full: No buffer space available (ENOBUFS)");
  EXPECT_EQ((SendResult{SendStatus::kInterfaceDown, ENETDOWN}).message(),
            "interface down: Network is down (ENETDOWN)");
  EXPECT_EQ((SendResult{SendStatus::kError, EINVAL}).message(),
            "send failed: Invalid argument (EINVAL)");
  ReceiveResult r;
  r.status = ReceiveStatus::kInterfaceDown;
  r.error_number = ENETDOWN;
  EXPECT_EQ(r.message(), "interface down: Network is down (ENETDOWN)");
}

// The plumbing over a datagram socketpair: what send() writes is one 16-byte datagram, what
// receive() reads back is the same frame, and a full peer queue (EAGAIN) is kQueueFull.
TEST(CanSocketPlumbing, SendAndReceiveOverADatagramPair) {
  const auto fds = datagram_pair();
  CanSocket a = CanSocket::adopt(fds[0], "pair-a");
  CanSocket b = CanSocket::adopt(fds[1], "pair-b");

  can_frame out{};
  out.can_id = 0x123;
  out.len = 3;
  out.data[0] = 0xDE;
  out.data[1] = 0xAD;
  out.data[2] = 0xBE;
  ASSERT_EQ(a.send(out).status, SendStatus::kOk);

  can_frame in{};
  const ReceiveResult got = b.receive(in);
  ASSERT_EQ(got.status, ReceiveStatus::kFrame) << got.message();
  EXPECT_FALSE(got.fd_frame);
  EXPECT_FALSE(got.receive_time.has_value());
  EXPECT_FALSE(got.dropped_frames_total.has_value());
  EXPECT_EQ(in.can_id, 0x123U);
  EXPECT_EQ(in.len, 3);
  EXPECT_EQ(std::memcmp(in.data, out.data, 3), 0);

  EXPECT_EQ(b.receive(in).status, ReceiveStatus::kWouldBlock);

  // Fill b's receive queue: the first refused send is kQueueFull/EAGAIN, never a block.
  int sent = 0;
  SendResult last{};
  for (; sent < 100000; ++sent) {
    last = a.send(out);
    if (!last.ok()) break;
  }
  EXPECT_GT(sent, 0);
  EXPECT_EQ(last.status, SendStatus::kQueueFull) << last.message();
  EXPECT_EQ(last.error_number, EAGAIN);
}

TEST(CanSocketPlumbing, FdFramesAreAcceptedOnlyByAnFdSocket) {
  const auto fds = datagram_pair();
  CanSocket a = CanSocket::adopt(fds[0], "pair-a", true);
  CanSocket classic = CanSocket::adopt(fds[1], "pair-b", false);

  canfd_frame out{};
  out.can_id = 0x7FF;
  out.len = 64;
  out.flags = CANFD_BRS;
  for (int i = 0; i < 64; ++i) out.data[i] = static_cast<__u8>(i * 3);
  ASSERT_EQ(a.send(out).status, SendStatus::kOk);
  ASSERT_EQ(a.send(out).status, SendStatus::kOk);

  // A classic socket refuses it through both overloads, consuming it each time.
  can_frame small{};
  const ReceiveResult as_classic = classic.receive(small);
  EXPECT_EQ(as_classic.status, ReceiveStatus::kError);
  EXPECT_EQ(as_classic.error_number, EMSGSIZE);
  canfd_frame big{};
  const ReceiveResult as_fd_on_classic = classic.receive(big);
  EXPECT_EQ(as_fd_on_classic.status, ReceiveStatus::kError);
  EXPECT_EQ(as_fd_on_classic.error_number, EMSGSIZE);
  EXPECT_EQ(classic.receive(big).status, ReceiveStatus::kWouldBlock);

  // The same frame received by an FD socket (roles swapped: a receives what classic sends).
  CanSocket fd_rx = CanSocket::adopt(::dup(classic.fd()), "dup", true);
  ASSERT_TRUE(fd_rx.is_open());
  ASSERT_EQ(a.send(out).status, SendStatus::kOk);
  const ReceiveResult got = fd_rx.receive(big);
  ASSERT_EQ(got.status, ReceiveStatus::kFrame) << got.message();
  EXPECT_TRUE(got.fd_frame);
  EXPECT_EQ(big.len, 64);
  EXPECT_EQ(big.flags, CANFD_BRS);
  EXPECT_EQ(std::memcmp(big.data, out.data, 64), 0);
}

TEST(CanSocketPlumbing, DatagramsOfAnyOtherSizeAreErrors) {
  const auto fds = datagram_pair();
  CanSocket rx = CanSocket::adopt(fds[1], "pair-b", true);
  const std::array<unsigned char, 5> odd{1, 2, 3, 4, 5};
  ASSERT_EQ(::send(fds[0], odd.data(), odd.size(), 0), 5);
  canfd_frame in{};
  const ReceiveResult got = rx.receive(in);
  EXPECT_EQ(got.status, ReceiveStatus::kError);
  EXPECT_EQ(got.error_number, EMSGSIZE);
  ::close(fds[0]);
}

TEST(CanSocketPlumbing, AClassicFrameThroughTheFdOverloadHasNoFdFlags) {
  const auto fds = datagram_pair();
  CanSocket rx = CanSocket::adopt(fds[1], "pair-b", true);
  can_frame out{};
  out.can_id = 0x10 | CAN_EFF_FLAG;
  out.len = 8;
  out.__pad = 0xFF;  // garbage where canfd_frame keeps its flags
  for (int i = 0; i < 8; ++i) out.data[i] = static_cast<__u8>(0xA0 + i);
  ASSERT_EQ(::send(fds[0], &out, sizeof out, 0), static_cast<ssize_t>(sizeof out));
  canfd_frame in{};
  in.data[40] = 0x55;
  const ReceiveResult got = rx.receive(in);
  ASSERT_EQ(got.status, ReceiveStatus::kFrame) << got.message();
  EXPECT_FALSE(got.fd_frame);
  EXPECT_EQ(in.can_id, 0x10U | CAN_EFF_FLAG);
  EXPECT_EQ(in.len, 8);
  EXPECT_EQ(in.flags, 0);
  EXPECT_EQ(std::memcmp(in.data, out.data, 8), 0);
  EXPECT_EQ(in.data[40], 0) << "bytes past a classic frame are cleared";
  ::close(fds[0]);
}

}  // namespace
}  // namespace gyrogate::gateway
