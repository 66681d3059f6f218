// The service manager's notifications (posix/systemd_notify.hpp) from the real gyrogate: a unix
// datagram socket bound here stands in for systemd's $NOTIFY_SOCKET; the daemon reads a pty fed
// with STIM300 frames. It must send READY=1, then WATCHDOG=1 again and again (WATCHDOG_USEC set)
// while its serial thread runs, and STOPPING=1 at SIGTERM. (Withholding the feed when the serial
// thread stops turning is tested on WatchdogFeed, gateway/watchdog_feed_test.cpp: a serial
// thread cannot be stopped from outside alone.)
#include "posix/systemd_notify.hpp"

#include <poll.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <cstdlib>
#include <cstring>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "posix/pty_pair.hpp"
#include "posix/unique_fd.hpp"
#include "protocol/frame_encoder.hpp"
#include "protocol/frame_presets.hpp"
#include "tests/gateway/daemon_process.hpp"
#include "tests/gateway/scratch_dir.hpp"

namespace gyrogate::testing {
namespace {

using namespace std::chrono_literals;

// A bound unix datagram socket at `path` (what systemd listens on).
posix::UniqueFd bind_datagram(const std::string& path) {
  posix::UniqueFd fd(::socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC, 0));
  sockaddr_un a{};
  a.sun_family = AF_UNIX;
  std::strncpy(a.sun_path, path.c_str(), sizeof a.sun_path - 1);
  EXPECT_EQ(::bind(fd.get(), reinterpret_cast<const sockaddr*>(&a), sizeof a), 0)
      << std::strerror(errno);
  return fd;
}

// The next datagram, or "" when none came within `limit`.
std::string next_message(const posix::UniqueFd& fd, std::chrono::milliseconds limit = 20s) {
  pollfd p{fd.get(), POLLIN, 0};
  if (::poll(&p, 1, static_cast<int>(limit.count())) <= 0) return {};
  char buf[256];
  const ssize_t n = ::recv(fd.get(), buf, sizeof buf, 0);
  return n > 0 ? std::string(buf, static_cast<std::size_t>(n)) : std::string();
}

// Sets an environment variable for the scope (children started meanwhile inherit it).
class ScopedEnv {
 public:
  ScopedEnv(const char* name, const std::string& value) : name_(name) {
    ::setenv(name, value.c_str(), 1);
  }
  ~ScopedEnv() { ::unsetenv(name_); }

 private:
  const char* name_;
};

TEST(SystemdNotifier, WithoutNotifySocketSendsNothing) {
  ::unsetenv("NOTIFY_SOCKET");
  auto n = posix::SystemdNotifier::from_environment();
  ASSERT_TRUE(n) << n.error().message();
  EXPECT_FALSE(n.value().enabled());
  EXPECT_TRUE(n.value().send("READY=1"));
}

TEST(SystemdNotifier, ReadsTheWatchdogIntervalAndSendsDatagrams) {
  ScratchDir dir;
  const std::string path = (dir / "notify").string();
  const posix::UniqueFd listener = bind_datagram(path);
  const ScopedEnv socket_env("NOTIFY_SOCKET", path);
  const ScopedEnv usec_env("WATCHDOG_USEC", "3000000");
  const ScopedEnv pid_env("WATCHDOG_PID", std::to_string(::getpid()));
  auto n = posix::SystemdNotifier::from_environment();
  ASSERT_TRUE(n) << n.error().message();
  ASSERT_TRUE(n.value().watchdog_interval());
  EXPECT_EQ(*n.value().watchdog_interval(), 3s);
  ASSERT_TRUE(n.value().send("READY=1"));
  EXPECT_EQ(next_message(listener), "READY=1");
  {
    const ScopedEnv other_pid("WATCHDOG_PID", "1");  // the watchdog is another process's
    auto other = posix::SystemdNotifier::from_environment();
    ASSERT_TRUE(other);
    EXPECT_FALSE(other.value().watchdog_interval());
  }
  const ScopedEnv bad("WATCHDOG_USEC", "soon");
  EXPECT_FALSE(posix::SystemdNotifier::from_environment());
}

TEST(SystemdNotifier, TheDaemonSendsReadyThenFeedsTheWatchdogThenStopping) {
  ScratchDir dir;
  const std::string path = (dir / "notify").string();
  const posix::UniqueFd listener = bind_datagram(path);
  auto pty = posix::PtyPair::open({(dir / "gyro").string()});
  ASSERT_TRUE(pty) << pty.error().message();
  // A gyro stream in the pty's buffer: the serial thread decodes it, then waits on read().
  const protocol::FrameEncoder encoder(protocol::stim300_rate_layout());
  std::vector<std::uint8_t> bytes;
  for (std::uint32_t i = 0; i < 200; ++i) {
    protocol::GyroSample s;
    s.rate_x_dps = 1.0;
    s.counter = i;
    (void)encoder.append(s, bytes);
  }
  ASSERT_TRUE(pty.value().write_all(bytes, 5s));

  const ScopedEnv socket_env("NOTIFY_SOCKET", path);
  const ScopedEnv usec_env("WATCHDOG_USEC", "400000");  // a feed every 200 ms
  ::unsetenv("WATCHDOG_PID");
  Daemon d({"--device", (dir / "gyro").string(), "--can-interface", "gyrogate-none", "--no-modbus"},
           dir / "log.txt");
  EXPECT_EQ(next_message(listener), "READY=1") << d.log();
  EXPECT_EQ(next_message(listener), "WATCHDOG=1") << d.log();
  EXPECT_EQ(next_message(listener), "WATCHDOG=1") << d.log();
  EXPECT_TRUE(d.wait_for_log("systemd watchdog: WatchdogSec 400 ms")) << d.log();
  d.signal(SIGTERM);
  std::string m;
  do {
    m = next_message(listener);
  } while (m == "WATCHDOG=1");
  EXPECT_EQ(m, "STOPPING=1") << d.log();
  EXPECT_EQ(d.wait_exit(), 0) << d.log();
}

}  // namespace
}  // namespace gyrogate::testing
