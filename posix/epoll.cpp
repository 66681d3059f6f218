#include "posix/epoll.hpp"

#include <cerrno>

#include "posix/errno_text.hpp"

namespace gyrogate::posix {

Expected<Epoll> Epoll::create() {
  const int fd = ::epoll_create1(EPOLL_CLOEXEC);
  if (fd < 0) return Error{"epoll", "epoll_create1 failed: " + posix::describe_errno(errno)};
  return Epoll(posix::UniqueFd(fd));
}

Status Epoll::add(int fd, std::uint32_t events, std::uint64_t tag) {
  epoll_event ev{};
  ev.events = events;
  ev.data.u64 = tag;
  if (::epoll_ctl(fd_.get(), EPOLL_CTL_ADD, fd, &ev) != 0) {
    return Error{"epoll", "epoll_ctl(ADD, fd " + std::to_string(fd) +
                              ") failed: " + posix::describe_errno(errno)};
  }
  return Done{};
}

void Epoll::remove(int fd) noexcept {
  if (fd >= 0) ::epoll_ctl(fd_.get(), EPOLL_CTL_DEL, fd, nullptr);
}

Expected<std::size_t> Epoll::wait(std::span<epoll_event> events, std::chrono::nanoseconds timeout) {
  int timeout_ms = -1;
  if (timeout.count() >= 0) {
    const auto ms = std::chrono::ceil<std::chrono::milliseconds>(timeout).count();
    timeout_ms = ms > 60'000 ? 60'000 : static_cast<int>(ms);
  }
  const int n = ::epoll_wait(fd_.get(), events.data(), static_cast<int>(events.size()), timeout_ms);
  if (n < 0) {
    if (errno == EINTR) return std::size_t{0};
    return Error{"epoll", "epoll_wait failed: " + posix::describe_errno(errno)};
  }
  return static_cast<std::size_t>(n);
}

}  // namespace gyrogate::posix
