// minimal_node: the reference of nmt_sync_bench. The least a program can do to obey NMT and
// answer SYNC on the gateway's path, with nothing else to do: one thread, poll() over the tty
// and a CAN socket that receives only NMT (id 0x000) and SYNC (0x080).
//
//   minimal_node [--sync] [--realtime-priority N] DEVICE CAN_INTERFACE
//
// Every complete 18-byte chunk read from DEVICE (raw, VMIN 1) becomes one classic frame 0x181
// (8 bytes, byte 6 = the chunk's byte 11, as minimal_relay) while the node is operational; an
// NMT command (2 bytes: specifier, node 0 or 1) 0x02 stops that, 0x01 starts it again. With
// --sync the chunks are read and not relayed; each SYNC is answered with one frame 0x181 (while
// operational). With --realtime-priority the thread runs under SCHED_FIFO at N (as gyrogate's
// serial thread with the same option).
//
// Prints "minimal_node: ready" on stderr once both are open; stops on SIGTERM / SIGINT or when
// the device hangs up. Exit codes: 0 clean stop, 1 a device or socket could not be opened,
// 2 usage.
#include <fcntl.h>
#include <linux/can.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <poll.h>
#include <pthread.h>
#include <sched.h>
#include <sys/socket.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <csignal>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

namespace {

constexpr std::size_t kChunkBytes = 18;
constexpr std::size_t kCounterByte = 11;
constexpr canid_t kRateId = 0x181;
constexpr canid_t kNmtId = 0x000;
constexpr canid_t kSyncId = 0x080;
constexpr int kCounterDataByte = 6;

volatile std::sig_atomic_t g_stop = 0;

void on_signal(int) { g_stop = 1; }

int fail(const char* what, const char* name) {
  std::fprintf(stderr, "minimal_node: %s %s: %s\n", what, name, std::strerror(errno));
  return 1;
}

}  // namespace

int main(int argc, char** argv) {
  bool sync = false;
  int priority = 0;
  int i = 1;
  for (; i < argc && argv[i][0] == '-' && argv[i][1] == '-'; ++i) {
    if (std::strcmp(argv[i], "--sync") == 0) {
      sync = true;
    } else if (std::strcmp(argv[i], "--realtime-priority") == 0 && i + 1 < argc) {
      priority = std::atoi(argv[++i]);
    } else {
      break;
    }
  }
  if (argc - i != 2) {
    std::fprintf(stderr,
                 "usage: minimal_node [--sync] [--realtime-priority N] DEVICE CAN_INTERFACE\n");
    return 2;
  }
  const char* device = argv[i];
  const char* ifname = argv[i + 1];

  struct sigaction sa {};
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGTERM, &sa, nullptr);
  sigaction(SIGINT, &sa, nullptr);

  if (priority > 0) {
    sched_param p{};
    p.sched_priority = priority;
    if (pthread_setschedparam(pthread_self(), SCHED_FIFO, &p) != 0) {
      std::fprintf(stderr, "minimal_node: SCHED_FIFO %d refused\n", priority);
    }
  }
  const int tty = ::open(device, O_RDWR | O_NOCTTY | O_CLOEXEC);
  if (tty < 0) return fail("cannot open", device);
  termios t{};
  if (::tcgetattr(tty, &t) != 0) return fail("tcgetattr", device);
  ::cfmakeraw(&t);
  t.c_cc[VMIN] = 1;
  t.c_cc[VTIME] = 0;
  if (::tcsetattr(tty, TCSANOW, &t) != 0) return fail("tcsetattr", device);

  const int can = ::socket(PF_CAN, SOCK_RAW | SOCK_CLOEXEC, CAN_RAW);
  if (can < 0) return fail("socket(PF_CAN) for", ifname);
  const can_filter filters[2] = {{kNmtId, CAN_SFF_MASK | CAN_EFF_FLAG | CAN_RTR_FLAG},
                                 {kSyncId, CAN_SFF_MASK | CAN_EFF_FLAG | CAN_RTR_FLAG}};
  if (::setsockopt(can, SOL_CAN_RAW, CAN_RAW_FILTER, filters, sizeof filters) != 0) {
    return fail("CAN_RAW_FILTER on", ifname);
  }
  sockaddr_can addr{};
  addr.can_family = AF_CAN;
  addr.can_ifindex = static_cast<int>(::if_nametoindex(ifname));
  if (addr.can_ifindex == 0) return fail("no interface", ifname);
  if (::bind(can, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0) {
    return fail("bind to", ifname);
  }
  std::fprintf(stderr, "minimal_node: ready (%s -> %s%s)\n", device, ifname,
               sync ? ", answering SYNC" : "");

  std::uint8_t buffer[4096];
  std::size_t have = 0;
  bool operational = true;
  std::uint8_t last_counter = 0;
  std::uint64_t sent = 0, nmt = 0, syncs = 0;
  can_frame out{};
  out.can_id = kRateId;
  out.len = 8;
  pollfd fds[2] = {{tty, POLLIN, 0}, {can, POLLIN, 0}};
  while (g_stop == 0) {
    if (::poll(fds, 2, 100) <= 0) continue;
    if ((fds[1].revents & POLLIN) != 0) {
      can_frame in{};
      if (::read(can, &in, sizeof in) == static_cast<ssize_t>(sizeof in)) {
        const canid_t id = in.can_id & CAN_SFF_MASK;
        if (id == kNmtId && in.len >= 2 && (in.data[1] == 0 || in.data[1] == 1)) {
          ++nmt;
          if (in.data[0] == 0x02) operational = false;
          if (in.data[0] == 0x01) operational = true;
        } else if (id == kSyncId && sync) {
          ++syncs;
          if (operational) {
            out.data[kCounterDataByte] = last_counter;
            if (::write(can, &out, sizeof out) == static_cast<ssize_t>(sizeof out)) ++sent;
          }
        }
      }
    }
    if ((fds[0].revents & (POLLIN | POLLHUP | POLLERR)) != 0) {
      const ssize_t n = ::read(tty, buffer + have, sizeof buffer - have);
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) break;  // hung up
      have += static_cast<std::size_t>(n);
      std::size_t at = 0;
      for (; have - at >= kChunkBytes; at += kChunkBytes) {
        last_counter = buffer[at + kCounterByte];
        if (sync || !operational) continue;
        out.data[kCounterDataByte] = last_counter;
        if (::write(can, &out, sizeof out) == static_cast<ssize_t>(sizeof out)) ++sent;
      }
      std::memmove(buffer, buffer + at, have - at);
      have -= at;
    }
  }
  std::fprintf(stderr, "minimal_node: stopped: %llu frames sent, %llu NMT, %llu SYNC\n",
               static_cast<unsigned long long>(sent), static_cast<unsigned long long>(nmt),
               static_cast<unsigned long long>(syncs));
  ::close(can);
  ::close(tty);
  return 0;
}
