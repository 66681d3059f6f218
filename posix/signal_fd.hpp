// Signals as readable events: SIGTERM, SIGINT (stop) and SIGHUP (reload the model) arrive on a
// signalfd that the gateway's control thread waits on, instead of interrupting it in a handler.
//
// block() must run in main() before any thread starts, so that every thread inherits the mask
// and the signals stay pending for the signalfd instead of killing the process.
// Ownership: move-only; owns the signalfd (closed once). Not thread-safe.
#pragma once

#include <initializer_list>
#include <optional>

#include "base/expected.hpp"
#include "posix/unique_fd.hpp"

namespace gyrogate::posix {

class SignalFd {
 public:
  // Blocks `signals` in the calling thread (sigprocmask) and opens a non-blocking signalfd for
  // them.
  [[nodiscard]] static Expected<SignalFd> block(std::initializer_list<int> signals);

  // The next pending signal's number, or std::nullopt when none is pending.
  [[nodiscard]] std::optional<int> next();

  [[nodiscard]] int fd() const noexcept { return fd_.get(); }

 private:
  explicit SignalFd(posix::UniqueFd fd) : fd_(std::move(fd)) {}
  posix::UniqueFd fd_;
};

}  // namespace gyrogate::posix
