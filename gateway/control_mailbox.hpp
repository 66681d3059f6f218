// Requests from the Modbus thread to the gateway's control thread: new settings (validated
// already), "reload the model", "reset the counters", "capture the bias", "restart the CANopen
// node". The control thread prepares what they change and hands it to the serial thread, which
// swaps it in between two serial reads (gateway/path_handover.hpp), so a change takes effect
// atomically between two samples; the Modbus thread never reaches into the data path from
// outside.
//
// Contract:
// - post() (any thread, typically the Modbus thread) merges into the pending request: the newest
//   settings replace older pending ones, the flags are OR-ed. It then wakes the control thread's
//   epoll through an eventfd (fd(), readable while a request is pending).
// - take() (the control thread, when fd() is readable) returns the pending request and clears
//   it. A mutex guards the slot; each side holds it only to move a Settings value, never across
//   a system call, so the control thread waits at most for such a move.
// Ownership: move-only through unique_ptr (the mutex does not move); owns the eventfd.
#pragma once

#include <memory>
#include <mutex>
#include <optional>

#include "base/expected.hpp"
#include "config/settings.hpp"
#include "posix/event_fd.hpp"

namespace gyrogate::gateway {

struct ControlRequest {
  std::optional<config::Settings> settings;  // apply these (validated by the poster)
  bool reload_model = false;
  bool reset_counters = false;
  // Start a bias capture (gateway/bias_capture.hpp); true: save the settings afterwards.
  std::optional<bool> capture_bias;
  // Restart the CANopen node as an NMT reset node does (boot-up; a pending node id applies).
  bool restart_node = false;

  [[nodiscard]] bool empty() const {
    return !settings && !reload_model && !reset_counters && !capture_bias && !restart_node;
  }
};

class ControlMailbox {
 public:
  // Creates the eventfd; the Error names the failed call.
  [[nodiscard]] static Expected<std::unique_ptr<ControlMailbox>> create();

  void post(ControlRequest request);
  [[nodiscard]] ControlRequest take();
  [[nodiscard]] int fd() const noexcept { return event_.fd(); }

 private:
  explicit ControlMailbox(posix::EventFd event) : event_(std::move(event)) {}

  posix::EventFd event_;
  std::mutex mutex_;
  ControlRequest pending_;
};

}  // namespace gyrogate::gateway
