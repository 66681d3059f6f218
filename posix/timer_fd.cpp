#include "posix/timer_fd.hpp"

#include <sys/timerfd.h>
#include <unistd.h>

#include <cerrno>
#include <cstdint>
#include <ctime>
#include <type_traits>

#include "posix/errno_text.hpp"

namespace gyrogate::posix {

static_assert(std::is_same_v<TimerFd::Clock, std::chrono::steady_clock>,
              "arm_at() passes steady_clock times to a CLOCK_MONOTONIC timerfd");

Expected<TimerFd> TimerFd::create() {
  const int fd = ::timerfd_create(CLOCK_MONOTONIC, TFD_NONBLOCK | TFD_CLOEXEC);
  if (fd < 0) return Error{"timer", "timerfd_create failed: " + posix::describe_errno(errno)};
  return TimerFd(posix::UniqueFd(fd));
}

void TimerFd::arm_at(Clock::time_point deadline) noexcept {
  auto ns = std::chrono::duration_cast<std::chrono::nanoseconds>(deadline.time_since_epoch());
  // it_value 0 would disarm the timer: a deadline at (or before) the clock's origin fires at once.
  if (ns.count() <= 0) ns = std::chrono::nanoseconds(1);
  itimerspec spec{};
  spec.it_value.tv_sec = static_cast<std::time_t>(ns.count() / 1'000'000'000);
  spec.it_value.tv_nsec = static_cast<long>(ns.count() % 1'000'000'000);
  (void)::timerfd_settime(fd_.get(), TFD_TIMER_ABSTIME, &spec, nullptr);
}

void TimerFd::clear() noexcept {
  std::uint64_t expirations = 0;
  while (::read(fd_.get(), &expirations, sizeof expirations) < 0 && errno == EINTR) {
  }
}

}  // namespace gyrogate::posix
