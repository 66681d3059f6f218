#include "posix/systemd_notify.hpp"

#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>

#include "posix/errno_text.hpp"

namespace gyrogate::posix {

namespace {

// The address of `name`: a path, or "@..." for the abstract namespace; length in *size.
std::optional<sockaddr_un> address_of(const std::string& name, socklen_t* size) {
  sockaddr_un a{};
  a.sun_family = AF_UNIX;
  if (name.empty() || name.size() > sizeof a.sun_path - 1) return std::nullopt;
  std::memcpy(a.sun_path, name.data(), name.size());
  if (name[0] == '@') a.sun_path[0] = '\0';
  *size = static_cast<socklen_t>(offsetof(sockaddr_un, sun_path) + name.size());
  return a;
}

}  // namespace

Expected<SystemdNotifier> SystemdNotifier::open(const std::string& socket_name,
                                                std::optional<std::chrono::microseconds> watchdog) {
  socklen_t size = 0;
  if (!address_of(socket_name, &size)) {
    return Error{"NOTIFY_SOCKET", "'" + socket_name + "' is not a usable unix socket name"};
  }
  const int fd = ::socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  if (fd < 0) return Error{"NOTIFY_SOCKET", "socket(AF_UNIX) failed: " + describe_errno(errno)};
  SystemdNotifier n;
  n.fd_ = UniqueFd(fd);
  n.name_ = socket_name;
  n.watchdog_ = watchdog;
  return n;
}

Expected<SystemdNotifier> SystemdNotifier::from_environment() {
  const char* socket_name = std::getenv("NOTIFY_SOCKET");
  if (socket_name == nullptr || *socket_name == '\0') return SystemdNotifier{};
  std::optional<std::chrono::microseconds> watchdog;
  if (const char* usec = std::getenv("WATCHDOG_USEC"); usec != nullptr && *usec != '\0') {
    char* end = nullptr;
    errno = 0;
    const unsigned long long v = std::strtoull(usec, &end, 10);
    if (errno != 0 || end == usec || *end != '\0' || v == 0) {
      return Error{"WATCHDOG_USEC", std::string("'") + usec + "' is not a positive number"};
    }
    watchdog = std::chrono::microseconds(v);
    // WATCHDOG_PID: the watchdog is for that process only (a child started by the service).
    if (const char* pid = std::getenv("WATCHDOG_PID"); pid != nullptr && *pid != '\0') {
      if (std::strtoll(pid, nullptr, 10) != static_cast<long long>(::getpid())) {
        watchdog.reset();
      }
    }
  }
  return open(socket_name, watchdog);
}

Status SystemdNotifier::send(std::string_view message) const {
  if (!enabled()) return Done{};
  socklen_t size = 0;
  const std::optional<sockaddr_un> a = address_of(name_, &size);
  ssize_t n = 0;
  do {
    n = ::sendto(fd_.get(), message.data(), message.size(), MSG_NOSIGNAL,
                 reinterpret_cast<const sockaddr*>(&*a), size);
  } while (n < 0 && errno == EINTR);
  if (n < 0) {
    return Error{"NOTIFY_SOCKET " + name_,
                 "sending '" + std::string(message) + "' failed: " + describe_errno(errno)};
  }
  return Done{};
}

}  // namespace gyrogate::posix
