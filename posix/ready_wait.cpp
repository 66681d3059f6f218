#include "posix/ready_wait.hpp"

#include <poll.h>

#include <array>

namespace gyrogate::posix {

Readiness wait_readable(int first, int second, int timeout_ms) {
  std::array<pollfd, 2> waits{pollfd{first, POLLIN, 0}, pollfd{second, POLLIN, 0}};
  Readiness r;
  r.ready = ::poll(waits.data(), waits.size(), timeout_ms);
  if (r.ready > 0) {
    r.first = waits[0].revents != 0;
    r.second = waits[1].revents != 0;
  }
  return r;
}

bool readable_now(int fd) {
  pollfd p{fd, POLLIN, 0};
  return ::poll(&p, 1, 0) > 0 && (p.revents & POLLIN) != 0;
}

}  // namespace gyrogate::posix
