#include "gateway/control_mailbox.hpp"

#include <sys/eventfd.h>
#include <unistd.h>

#include <cerrno>
#include <cstdint>

#include "posix/errno_text.hpp"

namespace gyrogate::gateway {

Expected<std::unique_ptr<ControlMailbox>> ControlMailbox::create() {
  const int fd = ::eventfd(0, EFD_NONBLOCK | EFD_CLOEXEC);
  if (fd < 0) return Error{"control mailbox", "eventfd failed: " + posix::describe_errno(errno)};
  return std::unique_ptr<ControlMailbox>(new ControlMailbox(posix::UniqueFd(fd)));
}

void ControlMailbox::post(ControlRequest request) {
  {
    std::lock_guard lock(mutex_);
    if (request.settings) pending_.settings = std::move(request.settings);
    pending_.reload_model |= request.reload_model;
    pending_.reset_counters |= request.reset_counters;
    if (request.capture_bias) pending_.capture_bias = request.capture_bias;
    pending_.restart_node |= request.restart_node;
  }
  const std::uint64_t one = 1;
  // EAGAIN only when the counter would overflow: the loop is woken already.
  (void)!::write(event_.get(), &one, sizeof one);
}

ControlRequest ControlMailbox::take() {
  std::uint64_t count = 0;
  (void)!::read(event_.get(), &count, sizeof count);
  std::lock_guard lock(mutex_);
  ControlRequest out = std::move(pending_);
  pending_ = {};
  return out;
}

}  // namespace gyrogate::gateway
