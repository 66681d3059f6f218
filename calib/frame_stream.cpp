#include "calib/frame_stream.hpp"

#include <fcntl.h>
#include <poll.h>
#include <stdlib.h>  // NOLINT(modernize-deprecated-headers): posix_openpt, grantpt, ptsname_r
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

namespace gyrogate::calib {
namespace {

using Clock = std::chrono::steady_clock;

constexpr std::chrono::milliseconds kDrainCheckInterval{10};
constexpr std::chrono::milliseconds kDrainQuietPeriod{100};

// "No such file or directory (ENOENT)"; no static buffer, so thread-safe.
std::string errno_text(int error_number) {
  const char* text = ::strerrordesc_np(error_number);
  const char* name = ::strerrorname_np(error_number);
  std::string out = text != nullptr ? text : "unknown error";
  out += " (";
  out += name != nullptr ? std::string(name) : "errno " + std::to_string(error_number);
  out += ")";
  return out;
}

Error call_failed(const std::string& where, const std::string& call, int error_number) {
  return Error{where, call + " failed: " + errno_text(error_number)};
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

// The target of the symlink at `path`, or "" when it is none.
std::string link_target(const std::string& path) {
  std::array<char, 256> buffer{};
  const ssize_t n = ::readlink(path.c_str(), buffer.data(), buffer.size());
  if (n <= 0 || static_cast<std::size_t>(n) >= buffer.size()) return {};
  return std::string(buffer.data(), static_cast<std::size_t>(n));
}

// link_path -> target, replacing an older symlink in one rename() (a reader finds the old link
// or the new one, never none); refuses any other kind of file at link_path.
Status make_link(const std::string& link_path, const std::string& target) {
  struct stat st {};
  if (::lstat(link_path.c_str(), &st) == 0 && !S_ISLNK(st.st_mode)) {
    return Error{link_path, "exists and is not a symbolic link; refusing to replace it"};
  }
  const std::string temporary = link_path + ".tmp-" + std::to_string(::getpid());
  ::unlink(temporary.c_str());
  if (::symlink(target.c_str(), temporary.c_str()) != 0) {
    return call_failed(link_path, "symlink('" + target + "', '" + temporary + "')", errno);
  }
  if (::rename(temporary.c_str(), link_path.c_str()) != 0) {
    const int e = errno;
    ::unlink(temporary.c_str());
    return call_failed(link_path, "rename('" + temporary + "')", e);
  }
  return Done{};
}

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
  s.path_ = path;
  s.fd_ = ::open(path.c_str(), O_WRONLY | O_NOCTTY | O_CLOEXEC | O_NONBLOCK);
  if (s.fd_ < 0) {
    return call_failed(path, "open(O_WRONLY | O_NOCTTY | O_CLOEXEC | O_NONBLOCK)", errno);
  }
  termios t{};
  if (::tcgetattr(s.fd_, &t) != 0) {
    const int e = errno;
    return Error{path,
                 "tcgetattr failed: " + errno_text(e) +
                     (e == ENOTTY ? ": not a terminal (give a serial device or a pty slave)" : "")};
  }
  ::cfmakeraw(&t);
  t.c_cflag |= CLOCAL | CREAD;
  t.c_cflag &= ~static_cast<tcflag_t>(CRTSCTS | CSTOPB | PARENB);
  t.c_iflag &= ~static_cast<tcflag_t>(IXON | IXOFF | IXANY);
  if (::cfsetispeed(&t, *speed) != 0 || ::cfsetospeed(&t, *speed) != 0) {
    return call_failed(path, "cfsetspeed(" + std::to_string(baud_bps) + ")", errno);
  }
  if (::tcsetattr(s.fd_, TCSANOW, &t) != 0) {
    return call_failed(path, "tcsetattr(raw, " + std::to_string(baud_bps) + " bit/s)", errno);
  }
  return s;
}

Expected<FrameStream> FrameStream::create_pty(const std::string& link_path) {
  const std::string where = link_path.empty() ? std::string("pseudo-terminal") : link_path;
  FrameStream s;  // owns every descriptor from here on: an early return closes them
  s.fd_ = ::posix_openpt(O_RDWR | O_NOCTTY | O_CLOEXEC);
  if (s.fd_ < 0) return call_failed(where, "posix_openpt(O_RDWR | O_NOCTTY | O_CLOEXEC)", errno);
  if (::grantpt(s.fd_) != 0) return call_failed(where, "grantpt", errno);
  if (::unlockpt(s.fd_) != 0) return call_failed(where, "unlockpt", errno);
  std::array<char, 128> name{};
  if (const int e = ::ptsname_r(s.fd_, name.data(), name.size()); e != 0) {
    return call_failed(where, "ptsname_r", e);
  }
  s.slave_path_ = name.data();

  // termios requests on the master act on the slave: raw, so no byte (0x0D, 0x11, ...) is
  // translated, swallowed or echoed. cfmakeraw's VMIN 1, VTIME 0 let a plain blocking reader
  // (cat, dd) wait for bytes; the gateway sets its own.
  termios t{};
  if (::tcgetattr(s.fd_, &t) != 0) return call_failed(where, "tcgetattr(master)", errno);
  ::cfmakeraw(&t);
  if (::tcsetattr(s.fd_, TCSANOW, &t) != 0) return call_failed(where, "tcsetattr(master)", errno);
  const int flags = ::fcntl(s.fd_, F_GETFL);
  if (flags < 0 || ::fcntl(s.fd_, F_SETFL, flags | O_NONBLOCK) != 0) {
    return call_failed(where, "fcntl(master, O_NONBLOCK)", errno);
  }

  s.pty_slave_fd_ = ::open(s.slave_path_.c_str(), O_RDONLY | O_NOCTTY | O_CLOEXEC | O_NONBLOCK);
  if (s.pty_slave_fd_ < 0) {
    return call_failed(where, "open('" + s.slave_path_ + "', O_RDONLY | O_NOCTTY)", errno);
  }

  if (!link_path.empty()) {
    if (Status made = make_link(link_path, s.slave_path_); !made) return made.error();
    s.path_ = link_path;
    s.owns_link_ = true;
  }
  return s;
}

FrameStream::FrameStream(FrameStream&& other) noexcept
    : fd_(std::exchange(other.fd_, -1)),
      pty_slave_fd_(std::exchange(other.pty_slave_fd_, -1)),
      path_(std::move(other.path_)),
      slave_path_(std::move(other.slave_path_)),
      owns_link_(std::exchange(other.owns_link_, false)) {}

FrameStream& FrameStream::operator=(FrameStream&& other) noexcept {
  if (this != &other) {
    close();
    fd_ = std::exchange(other.fd_, -1);
    pty_slave_fd_ = std::exchange(other.pty_slave_fd_, -1);
    path_ = std::move(other.path_);
    slave_path_ = std::move(other.slave_path_);
    owns_link_ = std::exchange(other.owns_link_, false);
  }
  return *this;
}

FrameStream::~FrameStream() { close(); }

const std::string& FrameStream::path() const noexcept {
  return path_.empty() ? slave_path_ : path_;
}

void FrameStream::close() noexcept {
  if (owns_link_) {
    // Leave a link that a newer pty has taken over.
    if (link_target(path_) == slave_path_) ::unlink(path_.c_str());
    owns_link_ = false;
  }
  if (pty_slave_fd_ >= 0) ::close(std::exchange(pty_slave_fd_, -1));
  if (fd_ >= 0) ::close(std::exchange(fd_, -1));
}

Expected<WriteProgress> FrameStream::write_all(std::span<const std::uint8_t> bytes,
                                               const WaitOptions& wait) {
  const std::string& where = path();
  if (fd_ < 0) return call_failed(where, "write", EBADF);
  WriteProgress progress;
  auto last_progress = Clock::now();
  while (progress.bytes_written < bytes.size()) {
    if (stop_requested(wait)) {
      progress.stopped = true;
      return progress;
    }
    const ssize_t n =
        ::write(fd_, bytes.data() + progress.bytes_written, bytes.size() - progress.bytes_written);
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
    pollfd p{fd_, POLLOUT, 0};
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
  if (fd_ < 0) return call_failed(where, "drain", EBADF);
  if (!is_pty()) {
    // A serial port: until the UART has sent the bytes. EINTR when a signal arrived.
    while (::tcdrain(fd_) != 0) {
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
    pollfd p{pty_slave_fd_, POLLIN, 0};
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
      if (::ioctl(pty_slave_fd_, FIONREAD, &pending) != 0) {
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
