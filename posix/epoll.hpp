// An epoll instance: the gateway's control thread's one place to wait for the CAN socket, the
// signalfd, the control mailbox and the timerfd at once (the serial port is not watched: the
// serial thread blocks in its own read()).
//
// Ownership: move-only; owns the epoll descriptor (closed once). The watched descriptors stay
// owned by their objects: remove() one before closing it (closing also removes it, but only
// when no duplicate of it is open).
// Errors are values naming the call and the errno text. Not thread-safe.
#pragma once

#include <sys/epoll.h>

#include <chrono>
#include <cstdint>
#include <span>

#include "base/expected.hpp"
#include "posix/unique_fd.hpp"

namespace gyrogate::posix {

class Epoll {
 public:
  [[nodiscard]] static Expected<Epoll> create();

  // Watches `fd` for `events` (EPOLLIN, ...); `tag` comes back in epoll_event::data.u64.
  [[nodiscard]] Status add(int fd, std::uint32_t events, std::uint64_t tag);
  // Stops watching `fd` (no error when it was not watched).
  void remove(int fd) noexcept;
  // Waits at most `timeout` (rounded up to whole milliseconds; negative: forever) for events.
  // Returns the number of events written to `events` (0 on timeout or EINTR), or the error.
  [[nodiscard]] Expected<std::size_t> wait(std::span<epoll_event> events,
                                           std::chrono::nanoseconds timeout);

  [[nodiscard]] int fd() const noexcept { return fd_.get(); }

 private:
  explicit Epoll(posix::UniqueFd fd) : fd_(std::move(fd)) {}
  posix::UniqueFd fd_;
};

}  // namespace gyrogate::posix
