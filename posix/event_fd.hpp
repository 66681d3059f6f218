// A counter one thread raises and another waits on (an eventfd): how the gateway's threads wake
// each other (the serial thread the control thread's epoll, the control thread the serial
// thread's poll() while its port is closed).
//
// Ownership: move-only; owns the eventfd (closed once). Thread-safe as the kernel object is:
// signal() from any thread, drain() from the thread that waits on fd().
// Errors: create() names the failed call; signal() and drain() cannot fail on a valid eventfd
// (signal() finds it full only after 2^64 - 2 unread signals; drain() on an unsignalled one
// does nothing: it is non-blocking).
#pragma once

#include <string_view>

#include "base/expected.hpp"
#include "posix/unique_fd.hpp"

namespace gyrogate::posix {

class EventFd {
 public:
  // A non-blocking, close-on-exec eventfd, not signalled; the Error names `where` (its user).
  [[nodiscard]] static Expected<EventFd> create(std::string_view where = "gateway");

  // Makes fd() readable (no system call beyond one write()).
  void signal() const noexcept;
  // Consumes the signals (fd() is not readable afterwards until signalled again).
  void drain() const noexcept;

  [[nodiscard]] int fd() const noexcept { return fd_.get(); }

 private:
  explicit EventFd(posix::UniqueFd fd) : fd_(std::move(fd)) {}
  posix::UniqueFd fd_;
};

}  // namespace gyrogate::posix
