// SerialPort through a real pseudo-terminal: line settings read back from the kernel, raw bytes
// end to end, non-blocking reads, hangup when the master closes, open() errors, ownership.
#include "gateway/serial_port.hpp"

#include <fcntl.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <poll.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <termios.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <chrono>
#include <cstdint>
#include <cstring>
#include <thread>
#include <utility>
#include <vector>

#include "gateway/termios2.hpp"
#include "posix/pty_pair.hpp"

namespace gyrogate::gateway {
namespace {

using ::testing::HasSubstr;
using namespace std::chrono_literals;

// An upper bound for an event that comes at once: never reached when things work, so generous
// for a loaded machine running a sanitizer build.
constexpr int kPollTimeoutMs = 20000;

bool fd_is_open(int fd) { return ::fcntl(fd, F_GETFD) != -1; }

// A pty whose line is cooked again, the way a fresh pty (or a tty someone used from a shell)
// starts: canonical, echo, signals, CR -> NL, XON/XOFF, NL -> CR NL on output. posix::PtyPair made
// it raw; undoing that makes every test here depend on SerialPort::open() alone for raw mode.
posix::PtyPair make_pty() {
  auto opened = posix::PtyPair::open();
  EXPECT_TRUE(opened.ok()) << opened.error().message();
  posix::PtyPair pty = std::move(opened).value();
  termios t{};
  EXPECT_EQ(::tcgetattr(pty.master_fd(), &t), 0);  // on a master: the slave's termios
  t.c_iflag |= ICRNL | IXON | IXANY | BRKINT | IMAXBEL;
  t.c_oflag |= OPOST | ONLCR;
  t.c_lflag |= ICANON | ECHO | ECHOE | ECHOK | ISIG | IEXTEN;
  t.c_cc[VMIN] = 1;
  EXPECT_EQ(::tcsetattr(pty.master_fd(), TCSANOW, &t), 0);
  return pty;
}

// qemu-user 7.2 (the arm64 suite's emulator, docs/testing.md) translates the termios bit rates
// only up to 460 800 bit/s: B500000 and above read back as B0 there. True when this process
// runs under such an emulator: `code` set on a fresh pty does not read back. Never on Linux.
bool rate_lost_by_emulator(speed_t code) {
  auto pty = posix::PtyPair::open();
  if (!pty.ok()) return false;
  termios t{};
  if (::tcgetattr(pty.value().master_fd(), &t) != 0) return false;
  ::cfsetospeed(&t, code);
  ::cfsetispeed(&t, code);
  if (::tcsetattr(pty.value().master_fd(), TCSANOW, &t) != 0) return false;
  termios back{};
  return ::tcgetattr(pty.value().master_fd(), &back) == 0 && ::cfgetospeed(&back) != code;
}

SerialPort open_port(const SerialOptions& options) {
  auto port = SerialPort::open(options);
  EXPECT_TRUE(port.ok()) << port.error().message();
  return std::move(port).value();
}

// Waits for POLLIN (or a hangup) on `fd`; returns revents, 0 on timeout.
short wait_readable(int fd) {
  pollfd p{fd, POLLIN, 0};
  const int r = ::poll(&p, 1, kPollTimeoutMs);
  return r > 0 ? p.revents : 0;
}

// Reads from the port until `count` bytes came, waiting with poll between reads.
std::vector<std::uint8_t> read_exactly(SerialPort& port, std::size_t count) {
  std::vector<std::uint8_t> out;
  std::array<std::uint8_t, 97> chunk{};  // odd size: several reads, split at odd places
  while (out.size() < count) {
    const ReadResult r = port.read(chunk);
    if (r.ok()) {
      out.insert(out.end(), chunk.begin(), chunk.begin() + static_cast<std::ptrdiff_t>(r.bytes));
    } else if (r.would_block()) {
      if (wait_readable(port.fd()) == 0) {
        ADD_FAILURE() << "no data within " << kPollTimeoutMs << " ms after " << out.size() << " of "
                      << count << " bytes";
        break;
      }
    } else {
      ADD_FAILURE() << r.message();
      break;
    }
  }
  return out;
}

termios read_termios(int fd) {
  termios t{};
  EXPECT_EQ(::tcgetattr(fd, &t), 0) << std::strerror(errno);
  return t;
}

void expect_raw(const termios& t) {
  EXPECT_EQ(t.c_lflag & (ICANON | ECHO | ECHONL | ISIG | IEXTEN), 0u);
  EXPECT_EQ(t.c_iflag & (ICRNL | INLCR | IGNCR | ISTRIP | IXON | IXOFF | IXANY | PARMRK), 0u);
  EXPECT_EQ(t.c_oflag & OPOST, 0u);
  EXPECT_EQ(t.c_cflag & CRTSCTS, 0u);
  EXPECT_EQ(t.c_cflag & (CLOCAL | CREAD), CLOCAL | CREAD);
  EXPECT_EQ(t.c_cflag & CSIZE, static_cast<tcflag_t>(CS8));
  EXPECT_EQ(t.c_cc[VMIN], 0);
  EXPECT_EQ(t.c_cc[VTIME], 0);
}

class SerialPortRate : public ::testing::TestWithParam<std::uint32_t> {};

TEST_P(SerialPortRate, NonStandardAndHighRatesAreSetWithTermios2AndReadBack) {
  posix::PtyPair pty = make_pty();
  if (termios2::Speeds probe; termios2::get_speeds(pty.master_fd(), probe) == ENOSYS) {
    // Only under an emulator: Linux has termios2 since 2.6.20 (docs/testing.md, the arm64 phase).
    GTEST_SKIP() << "TCGETS2 answers ENOSYS: qemu-user does not emulate termios2";
  }
  SerialOptions options;
  options.path = pty.device_path();
  options.baud = GetParam();
  SerialPort port = open_port(options);

  termios2::Speeds speeds;
  ASSERT_EQ(termios2::get_speeds(port.fd(), speeds), 0);
  EXPECT_EQ(speeds.output_baud, GetParam());
  EXPECT_EQ(speeds.input_baud, GetParam());
  EXPECT_TRUE(speeds.custom);  // CBAUD == BOTHER
  EXPECT_EQ(port.applied().baud, GetParam());
  EXPECT_TRUE(port.applied().via_termios2);
  EXPECT_TRUE(port.baud_applied());
  EXPECT_TRUE(port.is_pseudo_terminal());
  EXPECT_TRUE(port.applied().raw);
  expect_raw(read_termios(port.fd()));
}

// 921 600 and 1 843 200 are the STIM300's top rates; 1 843 200 and 123 457 have no B* constant.
INSTANTIATE_TEST_SUITE_P(Rates, SerialPortRate, ::testing::Values(921'600u, 1'843'200u, 123'457u));

TEST(SerialPortSettings, EvenParityAndTwoStopBitsAreRequestedAndAPtyKeepsOnlyTheStopBits) {
  posix::PtyPair pty = make_pty();
  SerialOptions options;
  options.path = pty.device_path();
  options.baud = 1'843'200;
  options.parity = Parity::kEven;
  options.stop_bits = StopBits::kTwo;

  // What open() asks for: PARENB without PARODD, CSTOPB, INPCK, raw.
  const TermiosWords request = raw_line_termios(
      options, TermiosWords{ICRNL | IXON, OPOST, CS7 | PARODD, ICANON | ECHO, 1, 5});
  EXPECT_EQ(request.cflag & (PARENB | PARODD | CSTOPB | CSIZE),
            static_cast<std::uint32_t>(PARENB | CSTOPB | CS8));
  EXPECT_EQ(request.iflag & (INPCK | ICRNL | IXON), static_cast<std::uint32_t>(INPCK));
  EXPECT_EQ(request.oflag & OPOST, 0u);
  EXPECT_EQ(request.lflag & (ICANON | ECHO), 0u);
  EXPECT_EQ(request.vmin, 0);
  EXPECT_EQ(request.vtime, 0);

  SerialPort port = open_port(options);
  const termios t = read_termios(port.fd());
  EXPECT_EQ(t.c_cflag & CSTOPB, static_cast<tcflag_t>(CSTOPB));
  // drivers/tty/pty.c clears PARENB (and forces CS8) on every termios change.
  EXPECT_EQ(t.c_cflag & PARENB, 0u);
  EXPECT_EQ(t.c_iflag & INPCK, static_cast<tcflag_t>(INPCK));
  expect_raw(t);
  EXPECT_EQ(port.applied().stop_bits, StopBits::kTwo);
  EXPECT_EQ(port.applied().parity, Parity::kNone);
  EXPECT_FALSE(port.framing_applied());
  EXPECT_TRUE(port.applied().raw);
}

TEST(SerialPortSettings, OddParityIsRequestedWithParodd) {
  SerialOptions options;
  options.parity = Parity::kOdd;
  const TermiosWords request = raw_line_termios(options, TermiosWords{});
  EXPECT_EQ(request.cflag & (PARENB | PARODD | CSTOPB),
            static_cast<std::uint32_t>(PARENB | PARODD));

  posix::PtyPair pty = make_pty();
  options.path = pty.device_path();
  SerialPort port = open_port(options);
  const termios t = read_termios(port.fd());
  EXPECT_EQ(t.c_cflag & (PARENB | PARODD | CSTOPB), static_cast<tcflag_t>(PARODD));
}

TEST(SerialPortSettings, NoParityOneStopBitReadsBackAsRequested) {
  posix::PtyPair pty = make_pty();
  SerialOptions options;
  options.path = pty.device_path();
  SerialPort port = open_port(options);
  EXPECT_TRUE(port.framing_applied());
  EXPECT_EQ(read_termios(port.fd()).c_cflag & (PARENB | CSTOPB), 0u);
}

TEST(SerialPortSettings, WithoutTermios2TheNearestStandardRateIsUsedAndFlagged) {
  if (rate_lost_by_emulator(B2000000)) {
    GTEST_SKIP()
        << "B2000000 and B921600 read back as B0: qemu-user translates rates up to B460800";
  }
  posix::PtyPair pty = make_pty();
  SerialOptions options;
  options.path = pty.device_path();
  options.allow_termios2 = false;
  options.baud = 1'843'200;
  {
    SerialPort port = open_port(options);
    EXPECT_FALSE(port.baud_applied());
    EXPECT_FALSE(port.applied().via_termios2);
    EXPECT_EQ(port.applied().baud, 2'000'000u);
    const termios t = read_termios(port.fd());
    EXPECT_EQ(::cfgetospeed(&t), static_cast<speed_t>(B2000000));
  }
  options.baud = 921'600;
  SerialPort port = open_port(options);
  EXPECT_TRUE(port.baud_applied());
  const termios t = read_termios(port.fd());
  EXPECT_EQ(::cfgetospeed(&t), static_cast<speed_t>(B921600));
}

TEST(SerialPortSettings, NearestStandardBaud) {
  EXPECT_EQ(nearest_standard_baud(1'843'200), 2'000'000u);
  EXPECT_EQ(nearest_standard_baud(921'600), 921'600u);
  EXPECT_EQ(nearest_standard_baud(377'400), 460'800u);
  EXPECT_EQ(nearest_standard_baud(1'000'001), 1'000'000u);
  EXPECT_EQ(nearest_standard_baud(1), 50u);
  EXPECT_EQ(nearest_standard_baud(9'000'000), 4'000'000u);
  EXPECT_EQ(nearest_standard_baud(1'750'000), 1'500'000u);  // a tie goes to the lower rate
}

TEST(SerialPortData, AllByteValuesPassUnchanged) {
  posix::PtyPair pty = make_pty();
  SerialOptions options;
  options.path = pty.device_path();
  options.baud = 1'843'200;
  SerialPort port = open_port(options);

  // 0x00-0xFF four times: CR, LF, XON (0x11), XOFF (0x13), ^C, ^D, ^Z, DEL... a cooked tty
  // would translate, eat or act on them.
  std::vector<std::uint8_t> sent(4 * 256);
  for (std::size_t i = 0; i < sent.size(); ++i) sent[i] = static_cast<std::uint8_t>(i);
  ASSERT_TRUE(pty.write_all(sent, 2000ms).ok());
  EXPECT_EQ(read_exactly(port, sent.size()), sent);

  std::array<std::uint8_t, 16> extra{};
  EXPECT_TRUE(port.read(extra).would_block()) << "no byte may be echoed or doubled";
}

TEST(SerialPortData, WritesReachTheMasterUnchanged) {
  posix::PtyPair pty = make_pty();
  SerialOptions options;
  options.path = pty.device_path();
  SerialPort port = open_port(options);
  const std::array<std::uint8_t, 6> bytes = {0x0D, 0x0A, 0x11, 0x13, 0x00, 0xFF};
  const WriteResult w = port.write(bytes);
  ASSERT_TRUE(w.ok()) << w.message();
  EXPECT_EQ(w.bytes, bytes.size());
  ASSERT_NE(wait_readable(pty.master_fd()) & POLLIN, 0);
  std::array<std::uint8_t, 16> got{};
  const ReadResult r = pty.read(got);
  ASSERT_TRUE(r.ok()) << r.message();
  EXPECT_EQ(std::vector<std::uint8_t>(got.begin(), got.begin() + static_cast<long>(r.bytes)),
            std::vector<std::uint8_t>(bytes.begin(), bytes.end()));
}

TEST(SerialPortData, ReadWithNothingQueuedReportsWouldBlock) {
  posix::PtyPair pty = make_pty();
  SerialOptions options;
  options.path = pty.device_path();
  SerialPort port = open_port(options);
  std::array<std::uint8_t, 8> buffer{};
  const ReadResult empty = port.read(buffer);
  EXPECT_EQ(empty.status, ReadStatus::kWouldBlock);
  EXPECT_EQ(empty.bytes, 0u);
  EXPECT_EQ(empty.message(), "no data");

  const std::array<std::uint8_t, 3> bytes = {1, 2, 3};
  ASSERT_TRUE(pty.write_all(bytes, 2000ms).ok());
  EXPECT_EQ(read_exactly(port, 3), std::vector<std::uint8_t>({1, 2, 3}));
  EXPECT_TRUE(port.read(buffer).would_block());
}

// read_timeout_ds > 0: one read() waits for the first byte (the gateway's serial thread makes
// one system call per wake-up this way) and gives up after the timeout.
TEST(SerialPortBlockingRead, WaitsForTheFirstByteAndTimesOutWithWouldBlock) {
  posix::PtyPair pty = make_pty();
  SerialOptions options;
  options.path = pty.device_path();
  options.read_timeout_ds = 1;
  SerialPort port = open_port(options);
  EXPECT_EQ(::fcntl(port.fd(), F_GETFL) & O_NONBLOCK, 0) << "the descriptor blocks";
  termios t{};
  ASSERT_EQ(::tcgetattr(port.fd(), &t), 0);
  EXPECT_EQ(t.c_cc[VMIN], 0);
  EXPECT_EQ(t.c_cc[VTIME], 1);

  std::array<std::uint8_t, 8> buffer{};
  const auto t0 = std::chrono::steady_clock::now();
  const ReadResult idle = port.read(buffer);
  const auto waited = std::chrono::steady_clock::now() - t0;
  EXPECT_EQ(idle.status, ReadStatus::kWouldBlock) << idle.message();
  // A lower bound only (a loaded machine makes it longer): the read did wait for the timer
  // (100 ms, kept by the tty driver in jiffies) instead of returning at once.
  EXPECT_GE(waited, 50ms);

  // A byte written while the read waits ends the wait with that byte.
  std::thread writer([&] {
    std::this_thread::sleep_for(20ms);
    const std::array<std::uint8_t, 2> bytes = {0x11, 0x13};
    EXPECT_TRUE(pty.write_all(bytes, 2000ms).ok());
  });
  std::vector<std::uint8_t> got;
  for (int i = 0; i < 100 && got.size() < 2; ++i) {
    const ReadResult r = port.read(buffer);
    if (r.ok()) got.insert(got.end(), buffer.begin(), buffer.begin() + r.bytes);
  }
  writer.join();
  EXPECT_EQ(got, std::vector<std::uint8_t>({0x11, 0x13}));
}

TEST(SerialPortBlockingRead, AHangupEndsAWaitingRead) {
  posix::PtyPair pty = make_pty();
  SerialOptions options;
  options.path = pty.device_path();
  options.read_timeout_ds = 255;  // 25.5 s: far longer than the hangup takes to arrive
  SerialPort port = open_port(options);
  const auto t0 = std::chrono::steady_clock::now();
  std::thread closer([&] {
    std::this_thread::sleep_for(20ms);
    pty.close();
  });
  std::array<std::uint8_t, 8> buffer{};
  const ReadResult r = port.read(buffer);
  closer.join();
  EXPECT_EQ(r.status, ReadStatus::kHangup) << r.message();
  // Whether the timer or the hangup ended the read: the timer would take 25.5 s.
  EXPECT_LT(std::chrono::steady_clock::now() - t0, 20s);
}

TEST(SerialPortData, BytesWrittenBeforeOpeningAreDiscardedUnlessAskedToKeep) {
  posix::PtyPair pty = make_pty();
  const std::array<std::uint8_t, 4> stale = {0xDE, 0xAD, 0xBE, 0xEF};
  SerialOptions options;
  options.path = pty.device_path();

  ASSERT_TRUE(pty.write_all(stale, 2000ms).ok());
  {
    options.discard_pending_input = false;
    SerialPort port = open_port(options);
    EXPECT_EQ(read_exactly(port, 4), std::vector<std::uint8_t>(stale.begin(), stale.end()));
  }
  ASSERT_TRUE(pty.write_all(stale, 2000ms).ok());
  options.discard_pending_input = true;
  SerialPort port = open_port(options);
  // A marker written after open() must be the first byte seen.
  const std::array<std::uint8_t, 1> marker = {0x5A};
  ASSERT_TRUE(pty.write_all(marker, 2000ms).ok());
  EXPECT_EQ(read_exactly(port, 1), std::vector<std::uint8_t>({0x5A}));
}

TEST(SerialPortHangup, ClosingTheMasterHangsThePortUp) {
  posix::PtyPair pty = make_pty();
  SerialOptions options;
  options.path = pty.device_path();
  SerialPort port = open_port(options);
  const std::string path = pty.slave_path();

  pty.close();
  // Observed on Linux 6.18: POLLIN | POLLERR | POLLHUP, then read() returns 0 (end of file).
  const short revents = wait_readable(port.fd());
  EXPECT_NE(revents & POLLHUP, 0) << "revents 0x" << std::hex << revents;
  EXPECT_NE(revents & POLLERR, 0) << "revents 0x" << std::hex << revents;
  std::array<std::uint8_t, 8> buffer{};
  const ReadResult r = port.read(buffer);
  EXPECT_EQ(r.status, ReadStatus::kHangup) << r.message();
  EXPECT_EQ(r.error_number, 0);
  EXPECT_EQ(r.message(), "device hung up (end of file)");
  EXPECT_TRUE(port.read(buffer).hangup()) << "a hangup is final";

  // The slave node is gone with its master: reopening fails until a new pty exists.
  auto again = SerialPort::open(options);
  ASSERT_FALSE(again.ok());
  EXPECT_THAT(again.error().message(), HasSubstr(path));
  EXPECT_THAT(again.error().message(), HasSubstr("ENOENT"));
}

TEST(SerialPortHangup, ErrnoClassification) {
  EXPECT_EQ(read_status_from_errno(EAGAIN), ReadStatus::kWouldBlock);
  EXPECT_EQ(read_status_from_errno(EIO), ReadStatus::kHangup);     // pty peer closed, hung up
  EXPECT_EQ(read_status_from_errno(ENXIO), ReadStatus::kHangup);   // USB adapter removed
  EXPECT_EQ(read_status_from_errno(ENODEV), ReadStatus::kHangup);  // USB adapter removed
  EXPECT_EQ(read_status_from_errno(EBADF), ReadStatus::kError);
  EXPECT_EQ(read_status_from_errno(EINVAL), ReadStatus::kError);
  EXPECT_THAT((ReadResult{ReadStatus::kHangup, 0, ENODEV}.message()), HasSubstr("ENODEV"));
}

TEST(SerialPortOpen, ANonExistentDeviceIsAnErrorNamingThePathAndTheCall) {
  SerialOptions options;
  options.path = "/dev/ttyGYRO-does-not-exist";
  auto port = SerialPort::open(options);
  ASSERT_FALSE(port.ok());
  EXPECT_EQ(port.error().where, "serial port '/dev/ttyGYRO-does-not-exist'");
  EXPECT_THAT(port.error().what, HasSubstr("open("));
  EXPECT_THAT(port.error().what, HasSubstr("No such file or directory (ENOENT)"));
}

TEST(SerialPortOpen, AFileThatIsNotATerminalIsRefused) {
  SerialOptions options;
  options.path = "/dev/null";
  auto port = SerialPort::open(options);
  ASSERT_FALSE(port.ok());
  EXPECT_THAT(port.error().what, HasSubstr("tcgetattr"));
  EXPECT_THAT(port.error().what, HasSubstr("ENOTTY"));
}

TEST(SerialPortOpen, OptionsOutOfRangeAreRefusedBeforeOpening) {
  SerialOptions options;
  EXPECT_THAT(SerialPort::open(options).error().what, HasSubstr("empty"));
  options.path = "/dev/null";
  options.baud = 0;
  EXPECT_THAT(SerialPort::open(options).error().what, HasSubstr("baud is 0"));
  options.baud = 9600;
  options.stop_bits = static_cast<StopBits>(3);
  EXPECT_THAT(SerialPort::open(options).error().what, HasSubstr("stop_bits is 3"));
}

// TIOCEXCL makes a second open fail with EBUSY, except for CAP_SYS_ADMIN. The second open runs
// in a child that drops root first (when the test runs as root), so the check means something
// either way.
int open_in_unprivileged_child(const std::string& path) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    if (::geteuid() == 0 && (::setgid(65534) != 0 || ::setuid(65534) != 0)) ::_exit(3);
    const int fd = ::open(path.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK);
    ::_exit(fd >= 0 ? 0 : (errno == EBUSY ? 1 : 2));
  }
  int status = 0;
  EXPECT_EQ(::waitpid(pid, &status, 0), pid);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

TEST(SerialPortOpen, ExclusiveAccessRefusesASecondOpener) {
  posix::PtyPair pty = make_pty();
  ASSERT_EQ(::chmod(pty.slave_path().c_str(), 0666), 0) << std::strerror(errno);
  SerialOptions options;
  options.path = pty.device_path();
  {
    SerialPort shared = open_port(options);
    EXPECT_EQ(open_in_unprivileged_child(pty.slave_path()), 0) << "0: opened, 1: EBUSY";
  }
  options.exclusive = true;
  SerialPort exclusive = open_port(options);
  EXPECT_EQ(open_in_unprivileged_child(pty.slave_path()), 1) << "0: opened, 1: EBUSY";
}

TEST(SerialPortOwnership, MovingTransfersTheDescriptorAndClosesItOnce) {
  posix::PtyPair pty = make_pty();
  SerialOptions options;
  options.path = pty.device_path();
  // The STIM300's rate; under qemu-user, which loses it (rate_lost_by_emulator), one it keeps.
  options.baud = rate_lost_by_emulator(B921600) ? 460'800 : 921'600;
  SerialPort first = open_port(options);
  const int fd = first.fd();
  ASSERT_GE(fd, 0);
  {
    SerialPort second(std::move(first));
    EXPECT_EQ(second.fd(), fd);
    EXPECT_EQ(second.path(), pty.slave_path());
    EXPECT_EQ(second.applied().baud, options.baud);
    EXPECT_EQ(first.fd(), -1);  // NOLINT(bugprone-use-after-move): the moved-from state
    EXPECT_FALSE(first.is_open());
    std::array<std::uint8_t, 4> buffer{};
    const ReadResult r = first.read(buffer);
    EXPECT_EQ(r.status, ReadStatus::kError);
    EXPECT_EQ(r.error_number, EBADF);

    // The moved-to port still reads.
    const std::array<std::uint8_t, 2> bytes = {0x42, 0x43};
    ASSERT_TRUE(pty.write_all(bytes, 2000ms).ok());
    EXPECT_EQ(read_exactly(second, 2), std::vector<std::uint8_t>({0x42, 0x43}));
  }
  EXPECT_FALSE(fd_is_open(fd));
  // The number may be reused now; the moved-from port must not close it on destruction.
  const int reused = ::open("/dev/null", O_RDONLY | O_CLOEXEC);
  EXPECT_EQ(reused, fd);
  { SerialPort gone(std::move(first)); }
  EXPECT_TRUE(fd_is_open(reused));
  ::close(reused);
}

TEST(SerialPortOwnership, MoveAssignmentClosesTheOldDescriptor) {
  posix::PtyPair pty = make_pty();
  SerialOptions options;
  options.path = pty.device_path();
  SerialPort a = open_port(options);
  SerialPort b = open_port(options);
  const int a_fd = a.fd();
  const int b_fd = b.fd();
  a = std::move(b);
  EXPECT_EQ(a.fd(), b_fd);
  EXPECT_FALSE(fd_is_open(a_fd));
  EXPECT_TRUE(fd_is_open(b_fd));
}

}  // namespace
}  // namespace gyrogate::gateway
