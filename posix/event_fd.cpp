#include "posix/event_fd.hpp"

#include <sys/eventfd.h>
#include <unistd.h>

#include <cerrno>
#include <cstdint>
#include <string>

#include "posix/errno_text.hpp"

namespace gyrogate::posix {

Expected<EventFd> EventFd::create(std::string_view where) {
  posix::UniqueFd fd(::eventfd(0, EFD_NONBLOCK | EFD_CLOEXEC));
  if (!fd.valid()) {
    return Error{std::string(where), "eventfd failed: " + posix::describe_errno(errno)};
  }
  return EventFd(std::move(fd));
}

void EventFd::signal() const noexcept {
  const std::uint64_t one = 1;
  (void)!::write(fd_.get(), &one, sizeof one);  // EAGAIN only when already readable enough
}

void EventFd::drain() const noexcept {
  std::uint64_t count = 0;
  (void)!::read(fd_.get(), &count, sizeof count);
}

}  // namespace gyrogate::posix
