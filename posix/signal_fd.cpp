#include "posix/signal_fd.hpp"

#include <signal.h>
#include <sys/signalfd.h>
#include <unistd.h>

#include <cerrno>

#include "posix/errno_text.hpp"

namespace gyrogate::posix {

Expected<SignalFd> SignalFd::block(std::initializer_list<int> signals) {
  sigset_t mask;
  sigemptyset(&mask);
  for (const int s : signals) sigaddset(&mask, s);
  if (::sigprocmask(SIG_BLOCK, &mask, nullptr) != 0) {
    return Error{"signals", "sigprocmask failed: " + posix::describe_errno(errno)};
  }
  const int fd = ::signalfd(-1, &mask, SFD_NONBLOCK | SFD_CLOEXEC);
  if (fd < 0) return Error{"signals", "signalfd failed: " + posix::describe_errno(errno)};
  return SignalFd(posix::UniqueFd(fd));
}

std::optional<int> SignalFd::next() {
  signalfd_siginfo info{};
  for (;;) {
    const ssize_t n = ::read(fd_.get(), &info, sizeof info);
    if (n == static_cast<ssize_t>(sizeof info)) return static_cast<int>(info.ssi_signo);
    if (n < 0 && errno == EINTR) continue;
    return std::nullopt;
  }
}

}  // namespace gyrogate::posix
