#include "calib/stream/frame_stream.hpp"

#include <fcntl.h>
#include <poll.h>
#include <sys/ioctl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <optional>
#include <utility>

#include "posix/errno_text.hpp"

namespace gyrogate::calib {
namespace {

using Clock = std::chrono::steady_clock;

constexpr std::chrono::milliseconds kDrainCheckInterval{10};
constexpr std::chrono::milliseconds kDrainQuietPeriod{100};

Error call_failed(const std::string& where, const std::string& call, int error_number) {
  return Error{where, call + " failed: " + posix::describe_errno(error_number)};
}

bool stop_requested(const WaitOptions& wait) {
  return wait.stop != nullptr && wait.stop->load(std::memory_order_relaxed);
}

// Milliseconds for the next poll: one chunk, or less when the stall timeout ends sooner.
int poll_chunk_ms(const WaitOptions& wait, Clock::time_point last_progress) {
  auto chunk = kWaitChunk;
  if (wait.stall_timeout) {
    const auto left = std::chrono::ceil<std::chrono::milliseconds>(
        last_progress + *wait.stall_timeout - Clock::now());
    chunk = std::clamp(left, std::chrono::milliseconds{0}, chunk);
  }
  return static_cast<int>(chunk.count());
}

bool stalled(const WaitOptions& wait, Clock::time_point last_progress) {
  return wait.stall_timeout && Clock::now() - last_progress >= *wait.stall_timeout;
}

std::string seconds_text(std::chrono::milliseconds d) {
  std::array<char, 32> text{};
  std::snprintf(text.data(), text.size(), "%g", static_cast<double>(d.count()) / 1000.0);
  return text.data();
}

// Sleeps for ms milliseconds (less when a signal arrives).
void pause_ms(int ms) { ::poll(nullptr, 0, ms); }

struct StandardRate {
  std::uint32_t baud_bps;
  speed_t speed;
};

constexpr std::array<StandardRate, 30> kStandardRates = {{
    {50, B50},           {75, B75},           {110, B110},         {134, B134},
    {150, B150},         {200, B200},         {300, B300},         {600, B600},
    {1200, B1200},       {1800, B1800},       {2400, B2400},       {4800, B4800},
    {9600, B9600},       {19200, B19200},     {38400, B38400},     {57600, B57600},
    {115200, B115200},   {230400, B230400},   {460800, B460800},   {500000, B500000},
    {576000, B576000},   {921600, B921600},   {1000000, B1000000}, {1152000, B1152000},
    {1500000, B1500000}, {2000000, B2000000}, {2500000, B2500000}, {3000000, B3000000},
    {3500000, B3500000}, {4000000, B4000000},
}};

}  // namespace

std::optional<speed_t> termios_speed(std::uint32_t baud_bps) {
  for (const StandardRate& r : kStandardRates) {
    if (r.baud_bps == baud_bps) return r.speed;
  }
  return std::nullopt;
}

Expected<FrameStream> FrameStream::open_tty(const std::string& path, std::uint32_t baud_bps) {
  const std::optional<speed_t> speed = termios_speed(baud_bps);
  if (!speed) {
    return Error{path, "baud rate " + std::to_string(baud_bps) +
                           " is not a standard termios rate (e.g. 115200, 460800, 921600, "
                           "1000000, 2000000)"};
  }
  FrameStream s;
  s.tty_path_ = path;
  s.tty_.reset(::open(path.c_str(), O_WRONLY | O_NOCTTY | O_CLOEXEC | O_NONBLOCK));
  if (!s.tty_.valid()) {
    return call_failed(path, "open(O_WRONLY | O_NOCTTY | O_CLOEXEC | O_NONBLOCK)", errno);
  }
  termios t{};
  if (::tcgetattr(s.tty_.get(), &t) != 0) {
    const int e = errno;
    return Error{path,
                 "tcgetattr failed: " + posix::describe_errno(e) +
                     (e == ENOTTY ? ": not a terminal (give a serial device or a pty slave)" : "")};
  }
  ::cfmakeraw(&t);
  t.c_cflag |= CLOCAL | CREAD;
  t.c_cflag &= ~static_cast<tcflag_t>(CRTSCTS | CSTOPB | PARENB);
  t.c_iflag &= ~static_cast<tcflag_t>(IXON | IXOFF | IXANY);
  if (::cfsetispeed(&t, *speed) != 0 || ::cfsetospeed(&t, *speed) != 0) {
    return call_failed(path, "cfsetspeed(" + std::to_string(baud_bps) + ")", errno);
  }
  if (::tcsetattr(s.tty_.get(), TCSANOW, &t) != 0) {
    return call_failed(path, "tcsetattr(raw, " + std::to_string(baud_bps) + " bit/s)", errno);
  }
  return s;
}

Expected<FrameStream> FrameStream::create_pty(const std::string& link_path) {
  const std::string where = link_path.empty() ? std::string("pseudo-terminal") : link_path;
  auto pair = posix::PtyPair::open(posix::PtyPairOptions{link_path});
  if (!pair) return Error{where, pair.error().what};
  FrameStream s;  // owns every descriptor from here on: an early return closes them
  s.pty_.emplace(std::move(pair).value());
  s.pty_slave_.reset(
      ::open(s.pty_->slave_path().c_str(), O_RDONLY | O_NOCTTY | O_CLOEXEC | O_NONBLOCK));
  if (!s.pty_slave_.valid()) {
    return call_failed(where, "open('" + s.pty_->slave_path() + "', O_RDONLY | O_NOCTTY)", errno);
  }
  return s;
}

int FrameStream::fd() const noexcept { return pty_ ? pty_->master_fd() : tty_.get(); }

const std::string& FrameStream::path() const noexcept {
  return pty_ ? pty_->device_path() : tty_path_;
}

const std::string& FrameStream::slave_path() const noexcept {
  static const std::string kNone;
  return pty_ ? pty_->slave_path() : kNone;
}

void FrameStream::close() noexcept {
  pty_slave_.reset();
  if (pty_) {
    pty_->close();  // removes the link if it still points to this pair's slave
    pty_.reset();
  }
  tty_.reset();
}

Expected<WriteProgress> FrameStream::write_all(std::span<const std::uint8_t> bytes,
                                               const WaitOptions& wait) {
  const std::string& where = path();
  const int fd = this->fd();
  if (fd < 0) return call_failed(where, "write", EBADF);
  WriteProgress progress;
  auto last_progress = Clock::now();
  while (progress.bytes_written < bytes.size()) {
    if (stop_requested(wait)) {
      progress.stopped = true;
      return progress;
    }
    const ssize_t n =
        ::write(fd, bytes.data() + progress.bytes_written, bytes.size() - progress.bytes_written);
    if (n > 0) {
      progress.bytes_written += static_cast<std::size_t>(n);
      last_progress = Clock::now();
      continue;
    }
    const int e = n < 0 ? errno : EAGAIN;
    if (e == EINTR) continue;
    if (e != EAGAIN && e != EWOULDBLOCK) return call_failed(where, "write", e);

    // The buffer is full: wait for room.
    if (stalled(wait, last_progress)) {
      return Error{where, "no byte taken for " + seconds_text(*wait.stall_timeout) + " s (wrote " +
                              std::to_string(progress.bytes_written) + " of " +
                              std::to_string(bytes.size()) +
                              " bytes of this batch): is a reader attached?"};
    }
    pollfd p{fd, POLLOUT, 0};
    const int r = ::poll(&p, 1, poll_chunk_ms(wait, last_progress));
    if (r < 0) {
      if (errno == EINTR) continue;
      return call_failed(where, "poll(POLLOUT)", errno);
    }
    if (r == 0 || (p.revents & POLLOUT) != 0) continue;
    if ((p.revents & POLLNVAL) != 0) return call_failed(where, "poll(POLLOUT)", EBADF);
    // POLLHUP or POLLERR without room. A pty master says POLLHUP while no descriptor of the slave
    // is open (not while ours is, but should it be): the bytes stay and a reader may come, so
    // wait a chunk (poll would return at once). A tty that hung up is gone for good.
    if (is_pty()) {
      pause_ms(poll_chunk_ms(wait, last_progress));
    } else {
      return Error{where, "the device hung up (poll: POLLHUP/POLLERR) with " +
                              std::to_string(bytes.size() - progress.bytes_written) +
                              " bytes of this batch unwritten"};
    }
  }
  return progress;
}

Expected<DrainEnd> FrameStream::drain(const WaitOptions& wait) {
  const std::string& where = path();
  const int fd = this->fd();
  if (fd < 0) return call_failed(where, "drain", EBADF);
  if (!is_pty()) {
    // A serial port: until the UART has sent the bytes. EINTR when a signal arrived.
    while (::tcdrain(fd) != 0) {
      if (errno != EINTR) return call_failed(where, "tcdrain", errno);
      if (stop_requested(wait)) return DrainEnd::kStopped;
    }
    return DrainEnd::kDrained;
  }
  // A pty: the slave's input queue (one per tty, shared by every descriptor of the slave) is
  // empty when the reader has read everything. poll(POLLIN) on our own slave descriptor also
  // waits for bytes the kernel is moving from the master at that moment. But a reader's read()
  // empties the line discipline a moment before it restarts the move of the bytes still in the
  // tty's flip buffer (seen under load: the queue looked empty, data followed 5 ms later), so
  // the queue must stay empty for kDrainQuietPeriod: closing the master earlier would drop them.
  auto last_progress = Clock::now();
  int last_pending = -1;
  auto empty_since = std::optional<Clock::time_point>();
  for (;;) {
    pollfd p{pty_slave_.get(), POLLIN, 0};
    const int r = ::poll(&p, 1, 0);
    if (r < 0 && errno != EINTR) return call_failed(where, "poll(slave, POLLIN)", errno);
    if (stop_requested(wait)) return DrainEnd::kStopped;
    if (r == 0) {
      if (!empty_since) empty_since = Clock::now();
      if (Clock::now() - *empty_since >= kDrainQuietPeriod) return DrainEnd::kDrained;
      last_progress = Clock::now();
    } else {
      empty_since.reset();
      int pending = 0;
      if (::ioctl(pty_slave_.get(), FIONREAD, &pending) != 0) {
        return call_failed(where, "ioctl(slave, FIONREAD)", errno);
      }
      if (pending != last_pending) {
        last_pending = pending;
        last_progress = Clock::now();
      } else if (stalled(wait, last_progress)) {
        return Error{where, "the reader took no byte for " + seconds_text(*wait.stall_timeout) +
                                " s (" + std::to_string(pending) + " bytes or more unread)"};
      }
    }
    pause_ms(static_cast<int>(kDrainCheckInterval.count()));
  }
}

}  // namespace gyrogate::calib
