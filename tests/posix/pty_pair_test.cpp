// posix::PtyPair: a raw line from the start, data both ways, what each side sees when the other
// closes, the stable symlink, ownership.
#include "posix/pty_pair.hpp"

#include <fcntl.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <poll.h>
#include <sys/stat.h>
#include <termios.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <chrono>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

namespace gyrogate::posix {
namespace {

using ::testing::HasSubstr;
using ::testing::StartsWith;
using namespace std::chrono_literals;
using posix::ReadResult;
using posix::ReadStatus;

// A bound for an event that comes at once: never reached when things work, so generous for a
// loaded machine running a sanitizer build.
constexpr int kPollTimeoutMs = 20000;

posix::PtyPair make_pty(const posix::PtyPairOptions& options = {}) {
  auto pty = posix::PtyPair::open(options);
  EXPECT_TRUE(pty.ok()) << pty.error().message();
  return std::move(pty).value();
}

bool fd_is_open(int fd) { return ::fcntl(fd, F_GETFD) != -1; }

short wait_for(int fd, short events) {
  pollfd p{fd, events, 0};
  return ::poll(&p, 1, kPollTimeoutMs) > 0 ? p.revents : 0;
}

// A slave descriptor opened with no termios change of our own.
int open_slave(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  EXPECT_GE(fd, 0) << path << ": " << std::strerror(errno);
  return fd;
}

std::string unique_link_path(const char* tag) {
  return (std::filesystem::temp_directory_path() /
          ("gyrogate-pty-" + std::string(tag) + "-" + std::to_string(::getpid())))
      .string();
}

TEST(PtyPair, OpensAMasterAndASlavePath) {
  posix::PtyPair pty = make_pty();
  EXPECT_TRUE(pty.is_open());
  EXPECT_GE(pty.master_fd(), 0);
  EXPECT_THAT(pty.slave_path(), StartsWith("/dev/pts/"));
  EXPECT_EQ(pty.device_path(), pty.slave_path());
  struct stat st {};
  ASSERT_EQ(::stat(pty.slave_path().c_str(), &st), 0);
  EXPECT_TRUE(S_ISCHR(st.st_mode));
  EXPECT_NE(::fcntl(pty.master_fd(), F_GETFL) & O_NONBLOCK, 0);
  EXPECT_NE(::fcntl(pty.master_fd(), F_GETFD) & FD_CLOEXEC, 0);
}

TEST(PtyPair, TheSlaveIsRawBeforeAnyoneConfiguresIt) {
  posix::PtyPair pty = make_pty();
  const int slave = open_slave(pty.slave_path());
  termios t{};
  ASSERT_EQ(::tcgetattr(slave, &t), 0);
  EXPECT_EQ(t.c_lflag & (ICANON | ECHO | ISIG | IEXTEN), 0u);
  EXPECT_EQ(t.c_iflag & (ICRNL | IXON | INLCR | IGNCR), 0u);
  EXPECT_EQ(t.c_oflag & OPOST, 0u);

  // Every byte value reaches the slave unchanged and nothing is echoed back.
  std::vector<std::uint8_t> sent(256);
  for (std::size_t i = 0; i < sent.size(); ++i) sent[i] = static_cast<std::uint8_t>(i);
  ASSERT_TRUE(pty.write_all(sent, 2000ms).ok());
  std::vector<std::uint8_t> got;
  std::array<std::uint8_t, 300> chunk{};
  while (got.size() < sent.size() && (wait_for(slave, POLLIN) & POLLIN) != 0) {
    const ssize_t n = ::read(slave, chunk.data(), chunk.size());
    if (n <= 0) break;
    got.insert(got.end(), chunk.begin(), chunk.begin() + n);
  }
  EXPECT_EQ(got, sent);
  std::array<std::uint8_t, 8> echo{};
  EXPECT_TRUE(pty.read(echo).would_block()) << "the slave echoed input back to the master";

  // And the other way: the slave's output is not post-processed (no LF -> CR LF).
  const std::array<std::uint8_t, 3> reply = {0x0A, 0x0D, 0x13};
  ASSERT_EQ(::write(slave, reply.data(), reply.size()), 3);
  ASSERT_NE(wait_for(pty.master_fd(), POLLIN) & POLLIN, 0);
  std::array<std::uint8_t, 8> back{};
  const ReadResult r = pty.read(back);
  ASSERT_TRUE(r.ok()) << r.message();
  EXPECT_EQ(std::vector<std::uint8_t>(back.begin(), back.begin() + static_cast<long>(r.bytes)),
            std::vector<std::uint8_t>(reply.begin(), reply.end()));
  ::close(slave);
}

TEST(PtyPair, ClosingTheSlaveGivesTheMasterPollhupAndEioUntilReopened) {
  posix::PtyPair pty = make_pty();
  std::array<std::uint8_t, 8> buffer{};
  EXPECT_TRUE(pty.read(buffer).would_block()) << "never opened: no hangup yet";

  int slave = open_slave(pty.slave_path());
  ::close(slave);
  EXPECT_NE(wait_for(pty.master_fd(), POLLIN) & POLLHUP, 0);
  const ReadResult r = pty.read(buffer);
  EXPECT_EQ(r.status, ReadStatus::kHangup);
  EXPECT_EQ(r.error_number, EIO);

  // Bytes written meanwhile are kept for the next opener.
  const std::array<std::uint8_t, 2> kept = {0x01, 0x02};
  ASSERT_TRUE(pty.write_all(kept, 2000ms).ok());
  slave = open_slave(pty.slave_path());
  EXPECT_TRUE(pty.read(buffer).would_block());
  ASSERT_NE(wait_for(slave, POLLIN) & POLLIN, 0);
  EXPECT_EQ(::read(slave, buffer.data(), buffer.size()), 2);
  EXPECT_EQ(buffer[0], 0x01);
  EXPECT_EQ(buffer[1], 0x02);
  ::close(slave);
}

TEST(PtyPair, WriteAllGivesUpWhenTheBufferIsFullAndNoSlaveIsOpen) {
  posix::PtyPair pty = make_pty();
  const int slave = open_slave(pty.slave_path());
  ::close(slave);  // from now on nobody reads
  const std::vector<std::uint8_t> lots(256 * 1024, 0x55);
  // POLLHUP ends the wait at once; the timeout (the other way to give up, with another message)
  // is long enough never to come first on a loaded machine.
  const Status s = pty.write_all(lots, 10s);
  ASSERT_FALSE(s.ok());
  EXPECT_THAT(s.error().message(), HasSubstr("no one has the slave open"));
}

TEST(PtyPair, ClosingTheMasterRemovesTheSlavePath) {
  posix::PtyPair pty = make_pty();
  const std::string path = pty.slave_path();
  const int slave = open_slave(path);
  pty.close();
  EXPECT_FALSE(pty.is_open());
  EXPECT_EQ(pty.master_fd(), -1);
  EXPECT_NE(wait_for(slave, POLLIN) & POLLHUP, 0);
  struct stat st {};
  EXPECT_NE(::stat(path.c_str(), &st), 0);
  EXPECT_EQ(errno, ENOENT);
  pty.close();  // idempotent
  std::array<std::uint8_t, 4> buffer{};
  EXPECT_EQ(pty.read(buffer).error_number, EBADF);
  EXPECT_FALSE(pty.write_all(buffer, 10ms).ok());
  ::close(slave);
}

TEST(PtyPair, LinkPathPointsAtTheSlaveAndFollowsARecreatedPair) {
  const std::string link = unique_link_path("link");
  std::filesystem::remove(link);
  std::string first_slave;
  {
    posix::PtyPair first = make_pty({.link_path = link});
    first_slave = first.slave_path();
    EXPECT_EQ(first.device_path(), link);
    EXPECT_EQ(std::filesystem::read_symlink(link).string(), first_slave);
    // The link opens the slave: a byte written at the master arrives there.
    const int via_link = open_slave(link);
    const std::array<std::uint8_t, 1> b = {0x7E};
    ASSERT_TRUE(first.write_all(b, 2000ms).ok());
    EXPECT_NE(wait_for(via_link, POLLIN) & POLLIN, 0);
    ::close(via_link);

    // A second pair takes the link over; the first one's close must leave it alone.
    posix::PtyPair second = make_pty({.link_path = link});
    EXPECT_EQ(std::filesystem::read_symlink(link).string(), second.slave_path());
    first.close();
    EXPECT_EQ(std::filesystem::read_symlink(link).string(), second.slave_path());
  }
  EXPECT_FALSE(std::filesystem::exists(std::filesystem::symlink_status(link)))
      << "the last owner removes its link";
}

TEST(PtyPair, LinkPathRefusesToReplaceARegularFile) {
  const std::string path = unique_link_path("file");
  {
    std::FILE* f = std::fopen(path.c_str(), "w");
    ASSERT_NE(f, nullptr);
    std::fclose(f);
  }
  auto pty = posix::PtyPair::open({.link_path = path});
  ASSERT_FALSE(pty.ok());
  EXPECT_THAT(pty.error().message(), HasSubstr("not a symbolic link"));
  EXPECT_TRUE(std::filesystem::is_regular_file(path));
  std::filesystem::remove(path);
}

TEST(PtyPair, MovingTransfersTheMasterAndClosesItOnce) {
  posix::PtyPair a = make_pty();
  const int fd = a.master_fd();
  const std::string path = a.slave_path();
  {
    posix::PtyPair b(std::move(a));
    EXPECT_EQ(b.master_fd(), fd);
    EXPECT_EQ(b.slave_path(), path);
    EXPECT_EQ(a.master_fd(), -1);  // NOLINT(bugprone-use-after-move): the moved-from state
    EXPECT_TRUE(fd_is_open(fd));
  }
  EXPECT_FALSE(fd_is_open(fd));

  posix::PtyPair c = make_pty();
  posix::PtyPair d = make_pty();
  const int c_fd = c.master_fd();
  const int d_fd = d.master_fd();
  c = std::move(d);
  EXPECT_EQ(c.master_fd(), d_fd);
  EXPECT_FALSE(fd_is_open(c_fd));
}

}  // namespace
}  // namespace gyrogate::posix
