// One system call each on a descriptor that never blocks the caller for longer than asked:
// write(2) once, poll(2) on one descriptor, the bytes waiting to be read (FIONREAD), tcdrain(3),
// and a pause. Outcomes are values with the errno (0: none), for callers that decide themselves
// what EINTR or EAGAIN mean. Any thread.
#pragma once

#include <poll.h>  // POLLIN, POLLOUT, POLLHUP, POLLERR, POLLNVAL for poll_one's events

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <span>

namespace gyrogate::posix {

struct WriteOutcome {
  std::size_t bytes = 0;  // taken by the kernel (0 when error is set)
  int error = 0;          // errno of a failed write(2) (EAGAIN: the buffer is full)
};
// One write(2) of `bytes` (a part may be taken).
[[nodiscard]] WriteOutcome write_some(int fd, std::span<const std::uint8_t> bytes);

struct PollOutcome {
  int ready = 0;      // poll(2)'s result: 1 ready, 0 timed out, -1 failed (error set)
  short revents = 0;  // the events that happened
  int error = 0;      // errno when ready == -1 (EINTR: a signal arrived)
};
// poll(2) on `fd` for `events`, up to `timeout` (0: look without waiting).
[[nodiscard]] PollOutcome poll_one(int fd, short events, std::chrono::milliseconds timeout);

struct PendingOutcome {
  int bytes = 0;  // bytes waiting to be read (FIONREAD)
  int error = 0;  // errno of a failed ioctl(2)
};
[[nodiscard]] PendingOutcome pending_input(int fd);

// tcdrain(3): waits until what was written to a terminal has been sent. 0, or the errno (EINTR
// when a signal arrived first).
[[nodiscard]] int drain_output(int fd);

// Sleeps for `duration` (less when a signal arrives).
void pause_for(std::chrono::milliseconds duration);

}  // namespace gyrogate::posix
