#include "gateway/control_mailbox.hpp"

namespace gyrogate::gateway {

Expected<std::unique_ptr<ControlMailbox>> ControlMailbox::create() {
  Expected<posix::EventFd> event = posix::EventFd::create("control mailbox");
  if (!event) return event.error();
  return std::unique_ptr<ControlMailbox>(new ControlMailbox(std::move(event).value()));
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
  event_.signal();  // full only when the counter would overflow: the loop is woken already
}

ControlRequest ControlMailbox::take() {
  event_.drain();
  std::lock_guard lock(mutex_);
  ControlRequest out = std::move(pending_);
  pending_ = {};
  return out;
}

}  // namespace gyrogate::gateway
