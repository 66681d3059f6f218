#include "posix/pty_pair.hpp"

#include <fcntl.h>
#include <poll.h>
#include <stdlib.h>  // NOLINT(modernize-deprecated-headers): posix_openpt, grantpt, ptsname_r
#include <sys/stat.h>
#include <termios.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <utility>

#include "posix/errno_text.hpp"

namespace gyrogate::posix {
namespace {

Error pty_error(const std::string& call, int error_number) {
  return Error{"pseudo-terminal", call + " failed: " + describe_errno(error_number)};
}

// The target of the symlink at `path`, or "" when it is not a readable symlink.
std::string link_target(const std::string& path) {
  std::array<char, 256> buffer{};
  const ssize_t n = ::readlink(path.c_str(), buffer.data(), buffer.size());
  if (n <= 0 || static_cast<std::size_t>(n) >= buffer.size()) return {};
  return std::string(buffer.data(), static_cast<std::size_t>(n));
}

// Points `link_path` at `target`: a new symlink beside it, renamed over the old one, so a reader
// sees either the old or the new pair, never no file.
Status make_link(const std::string& link_path, const std::string& target) {
  struct stat st {};
  if (::lstat(link_path.c_str(), &st) == 0 && !S_ISLNK(st.st_mode)) {
    return Error{link_path, "exists and is not a symbolic link; refusing to replace it"};
  }
  const std::string temporary = link_path + ".tmp" + std::to_string(::getpid());
  ::unlink(temporary.c_str());
  if (::symlink(target.c_str(), temporary.c_str()) != 0) {
    return Error{link_path,
                 "symlink('" + target + "', '" + temporary + "') failed: " + describe_errno(errno)};
  }
  if (::rename(temporary.c_str(), link_path.c_str()) != 0) {
    const int e = errno;
    ::unlink(temporary.c_str());
    return Error{link_path, "rename('" + temporary + "') failed: " + describe_errno(e)};
  }
  return Done{};
}

}  // namespace

Expected<PtyPair> PtyPair::open(const PtyPairOptions& options) {
  const int fd = ::posix_openpt(O_RDWR | O_NOCTTY | O_CLOEXEC);
  if (fd < 0) return pty_error("posix_openpt(O_RDWR | O_NOCTTY | O_CLOEXEC)", errno);
  // From here on the pair owns fd: an early return closes it.
  PtyPair pair(fd, {}, {});

  if (::grantpt(fd) != 0) return pty_error("grantpt", errno);
  if (::unlockpt(fd) != 0) return pty_error("unlockpt", errno);
  std::array<char, 128> name{};
  if (const int e = ::ptsname_r(fd, name.data(), name.size()); e != 0) {
    return pty_error("ptsname_r", e);
  }
  pair.slave_path_ = name.data();

  // On a pty master these act on the slave's termios (see the header).
  termios t{};
  if (::tcgetattr(fd, &t) != 0) return pty_error("tcgetattr(master)", errno);
  // cfmakeraw's VMIN 1, VTIME 0: a plain blocking reader of the slave (cat, dd) waits for
  // bytes; the gateway's serial port sets its own.
  ::cfmakeraw(&t);
  if (::tcsetattr(fd, TCSANOW, &t) != 0) return pty_error("tcsetattr(master, raw)", errno);

  const int flags = ::fcntl(fd, F_GETFL);
  if (flags < 0 || ::fcntl(fd, F_SETFL, flags | O_NONBLOCK) != 0) {
    return pty_error("fcntl(master, O_NONBLOCK)", errno);
  }

  if (!options.link_path.empty()) {
    if (Status s = make_link(options.link_path, pair.slave_path_); !s.ok()) return s.error();
    pair.link_path_ = options.link_path;
  }
  return pair;
}

PtyPair::PtyPair(int master_fd, std::string slave_path, std::string link_path) noexcept
    : master_fd_(master_fd), slave_path_(std::move(slave_path)), link_path_(std::move(link_path)) {}

PtyPair::PtyPair(PtyPair&& other) noexcept
    : master_fd_(std::exchange(other.master_fd_, -1)),
      slave_path_(std::move(other.slave_path_)),
      link_path_(std::exchange(other.link_path_, {})) {}

PtyPair& PtyPair::operator=(PtyPair&& other) noexcept {
  if (this != &other) {
    close();
    master_fd_ = std::exchange(other.master_fd_, -1);
    slave_path_ = std::move(other.slave_path_);
    link_path_ = std::exchange(other.link_path_, {});
  }
  return *this;
}

PtyPair::~PtyPair() { close(); }

const std::string& PtyPair::device_path() const noexcept {
  return link_path_.empty() ? slave_path_ : link_path_;
}

void PtyPair::close() noexcept {
  if (!link_path_.empty()) {
    // Leave a link that a newer pair has taken over.
    if (link_target(link_path_) == slave_path_) ::unlink(link_path_.c_str());
    link_path_.clear();
  }
  if (master_fd_ >= 0) {
    ::close(master_fd_);
    master_fd_ = -1;
  }
}

Status PtyPair::write_all(std::span<const std::uint8_t> bytes, std::chrono::milliseconds timeout) {
  if (master_fd_ < 0) return pty_error("write(master)", EBADF);
  using Clock = std::chrono::steady_clock;
  const auto no_room = [&](std::size_t done, const char* why) {
    return Error{
        "pseudo-terminal '" + slave_path_ + "'",
        "wrote " + std::to_string(done) + " of " + std::to_string(bytes.size()) + " bytes: " + why};
  };
  std::size_t done = 0;
  auto deadline = Clock::now() + timeout;  // moved on whenever bytes go out
  while (done < bytes.size()) {
    const ssize_t n = ::write(master_fd_, bytes.data() + done, bytes.size() - done);
    if (n > 0) {
      done += static_cast<std::size_t>(n);
      deadline = Clock::now() + timeout;
      continue;
    }
    const int e = n < 0 ? errno : EAGAIN;
    if (e == EINTR) continue;
    if (e != EAGAIN && e != EWOULDBLOCK) return pty_error("write(master)", e);
    const auto left = std::chrono::ceil<std::chrono::milliseconds>(deadline - Clock::now());
    if (left.count() <= 0) return no_room(done, "the buffer stayed full (is anyone reading?)");
    pollfd p{master_fd_, POLLOUT, 0};
    const int r = ::poll(&p, 1, static_cast<int>(left.count()));
    if (r < 0 && errno != EINTR) return pty_error("poll(master, POLLOUT)", errno);
    // POLLHUP: no slave descriptor is open, so nobody will make room.
    if (r > 0 && (p.revents & POLLHUP) != 0) {
      return no_room(done, "the buffer is full and no one has the slave open");
    }
  }
  return Done{};
}

ReadResult PtyPair::read(std::span<std::uint8_t> buffer) {
  if (master_fd_ < 0) return ReadResult{ReadStatus::kError, 0, EBADF};
  if (buffer.empty()) return ReadResult{ReadStatus::kData, 0, 0};
  for (;;) {
    const ssize_t n = ::read(master_fd_, buffer.data(), buffer.size());
    if (n > 0) return ReadResult{ReadStatus::kData, static_cast<std::size_t>(n), 0};
    if (n == 0) return ReadResult{ReadStatus::kWouldBlock, 0, 0};
    const int e = errno;
    if (e == EINTR) continue;
    return ReadResult{read_status_from_errno(e), 0, e};
  }
}

}  // namespace gyrogate::posix
