// minimal_relay: the reference of gateway_bench's latency scenario. The least a program can do on
// the gateway's path: read the tty, send one CAN frame per gyro frame. No decoding, no checksum,
// no model, no Modbus, no epoll, no timers, no log per frame.
//
//   minimal_relay DEVICE CAN_INTERFACE
//   minimal_relay DEVICE -          read only: no CAN socket, the chunks are only counted (what
//                                   merely reading the stream costs, for the CPU baseline)
//   minimal_relay --gateway-calls DEVICE CAN_INTERFACE
//                                   the same relay making the system calls of gyrogate's former
//                                   one-thread loop on the way from the tty to the CAN send:
//                                   epoll_wait, a non-blocking read (VMIN 0), a clock read, then
//                                   the send and a clock read after it. Kept as the measured
//                                   price of that sequence where system calls are dear
//                                   (User-Mode Linux: ~65 us each, clock_gettime included);
//                                   gyrogate itself now makes the plain relay's calls (a
//                                   blocking read, the send).
//
// Opens DEVICE raw and blocking (VMIN 1, VTIME 0), a raw CAN socket on CAN_INTERFACE that
// receives nothing (empty filter list), then reads; every complete 18-byte chunk (the STIM300
// rate datagram's length; the stream is assumed to start at a frame boundary, nothing is
// checked) becomes one classic frame of id 0x181, 8 bytes, all 0 except byte 6 = the chunk's byte
// 11 (the gyro's frame counter), which is where gyrogate's rate frame carries its own counter,
// so that one reader matches both programs' frames the same way.
//
// Prints "minimal_relay: ready" on stderr once both are open; stops on SIGTERM / SIGINT or when
// the device hangs up, and prints its counts. Exit codes: 0 clean stop, 1 a device or socket
// could not be opened, 2 usage.
#include <fcntl.h>
#include <linux/can.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <poll.h>
#include <sys/epoll.h>
#include <sys/socket.h>
#include <termios.h>
#include <time.h>
#include <unistd.h>

#include <cerrno>
#include <csignal>
#include <cstdint>
#include <cstdio>
#include <cstring>

namespace {

constexpr std::size_t kChunkBytes = 18;
constexpr std::size_t kCounterByte = 11;
constexpr canid_t kRelayId = 0x181;
constexpr int kCounterDataByte = 6;

volatile std::sig_atomic_t g_stop = 0;

void on_signal(int) { g_stop = 1; }

int fail(const char* what, const char* name) {
  std::fprintf(stderr, "minimal_relay: %s %s: %s\n", what, name, std::strerror(errno));
  return 1;
}

}  // namespace

int main(int argc, char** argv) {
  const bool gateway_calls = argc == 4 && std::strcmp(argv[1], "--gateway-calls") == 0;
  if (gateway_calls) {
    --argc;
    ++argv;
  }
  if (argc != 3) {
    std::fprintf(stderr, "usage: minimal_relay [--gateway-calls] DEVICE CAN_INTERFACE|-\n");
    return 2;
  }
  const char* device = argv[1];
  const char* ifname = argv[2];

  // No SA_RESTART: a blocking read() returns EINTR on SIGTERM.
  struct sigaction sa {};
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGTERM, &sa, nullptr);
  sigaction(SIGINT, &sa, nullptr);

  const int tty = ::open(device, O_RDWR | O_NOCTTY | O_CLOEXEC);
  if (tty < 0) return fail("cannot open", device);
  termios t{};
  if (::tcgetattr(tty, &t) != 0) return fail("tcgetattr", device);
  ::cfmakeraw(&t);
  t.c_cc[VMIN] = gateway_calls ? 0 : 1;
  t.c_cc[VTIME] = 0;
  if (::tcsetattr(tty, TCSANOW, &t) != 0) return fail("tcsetattr", device);

  const bool read_only = std::strcmp(ifname, "-") == 0;
  int can = -1;
  if (!read_only) {
    can = ::socket(PF_CAN, SOCK_RAW | SOCK_CLOEXEC, CAN_RAW);
    if (can < 0) return fail("socket(PF_CAN) for", ifname);
    if (::setsockopt(can, SOL_CAN_RAW, CAN_RAW_FILTER, nullptr, 0) != 0) {
      return fail("CAN_RAW_FILTER on", ifname);
    }
    sockaddr_can addr{};
    addr.can_family = AF_CAN;
    addr.can_ifindex = static_cast<int>(::if_nametoindex(ifname));
    if (addr.can_ifindex == 0) return fail("no interface", ifname);
    if (::bind(can, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0) {
      return fail("bind to", ifname);
    }
  }
  std::fprintf(stderr, "minimal_relay: ready (%s -> %s)\n", device, ifname);

  std::uint8_t buffer[4096];
  std::size_t have = 0;
  std::uint64_t bytes_read = 0, sent = 0, send_errors = 0;
  can_frame frame{};
  frame.can_id = kRelayId;
  frame.len = 8;
  int epoll = -1;
  if (gateway_calls) {
    ::fcntl(tty, F_SETFL, ::fcntl(tty, F_GETFL) | O_NONBLOCK);
    epoll = ::epoll_create1(EPOLL_CLOEXEC);
    epoll_event e{};
    e.events = EPOLLIN;
    if (epoll < 0 || ::epoll_ctl(epoll, EPOLL_CTL_ADD, tty, &e) != 0)
      return fail("epoll on", device);
  }
  timespec clock{};
  while (g_stop == 0) {
    if (gateway_calls) {
      epoll_event e{};
      if (::epoll_wait(epoll, &e, 1, 100) <= 0) continue;
    }
    const ssize_t n = ::read(tty, buffer + have, sizeof buffer - have);
    if (gateway_calls) {
      ::clock_gettime(CLOCK_MONOTONIC, &clock);
      if (n == 0 || (n < 0 && errno == EAGAIN)) {
        // VMIN 0: 0 is "nothing there" unless the tty hung up.
        pollfd p{tty, POLLIN, 0};
        if (::poll(&p, 1, 0) > 0 && (p.revents & (POLLHUP | POLLERR)) != 0) break;
        continue;
      }
    }
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) break;  // hung up (EIO / end of file)
    bytes_read += static_cast<std::uint64_t>(n);
    have += static_cast<std::size_t>(n);
    std::size_t at = 0;
    for (; have - at >= kChunkBytes; at += kChunkBytes) {
      frame.data[kCounterDataByte] = buffer[at + kCounterByte];
      if (read_only) {
        ++sent;
      } else if (::write(can, &frame, sizeof frame) == static_cast<ssize_t>(sizeof frame)) {
        ++sent;
      } else {
        ++send_errors;
      }
    }
    if (gateway_calls && at != 0) ::clock_gettime(CLOCK_MONOTONIC, &clock);
    std::memmove(buffer, buffer + at, have - at);
    have -= at;
  }
  std::fprintf(stderr,
               "minimal_relay: stopped: %llu bytes read, %llu frames %s, %llu send errors\n",
               static_cast<unsigned long long>(bytes_read), static_cast<unsigned long long>(sent),
               read_only ? "counted" : "sent", static_cast<unsigned long long>(send_errors));
  if (epoll >= 0) ::close(epoll);
  if (can >= 0) ::close(can);
  ::close(tty);
  return 0;
}
