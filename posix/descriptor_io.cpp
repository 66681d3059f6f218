#include "posix/descriptor_io.hpp"

#include <sys/ioctl.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>

namespace gyrogate::posix {

WriteOutcome write_some(int fd, std::span<const std::uint8_t> bytes) {
  const ssize_t n = ::write(fd, bytes.data(), bytes.size());
  if (n < 0) return {0, errno};
  return {static_cast<std::size_t>(n), 0};
}

PollOutcome poll_one(int fd, short events, std::chrono::milliseconds timeout) {
  pollfd p{fd, events, 0};
  const int r = ::poll(&p, 1, static_cast<int>(timeout.count()));
  if (r < 0) return {-1, 0, errno};
  return {r, p.revents, 0};
}

PendingOutcome pending_input(int fd) {
  int pending = 0;
  if (::ioctl(fd, FIONREAD, &pending) != 0) return {0, errno};
  return {pending, 0};
}

int drain_output(int fd) { return ::tcdrain(fd) == 0 ? 0 : errno; }

void pause_for(std::chrono::milliseconds duration) {
  ::poll(nullptr, 0, static_cast<int>(duration.count()));
}

}  // namespace gyrogate::posix
