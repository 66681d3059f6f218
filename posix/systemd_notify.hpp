// The service manager's notification protocol (sd_notify(3); systemd's "stable interface"
// https://systemd.io/NOTIFY/ ): one datagram per message, "READY=1", "WATCHDOG=1",
// "STOPPING=1", "STATUS=...", sent on the AF_UNIX datagram socket named by $NOTIFY_SOCKET (a
// path, or "@name" for the abstract namespace). Without $NOTIFY_SOCKET (not started by systemd
// with Type=notify) every send does nothing.
//
// Written here instead of linking libsystemd's sd_notify(): Debian 12's libsystemd-dev is tied to
// the exact version of the installed systemd (installing it upgrades systemd itself on a machine
// that lags a point release), and the daemon would link all of libsystemd for the ~40 lines
// below; the protocol is documented and stable.
//
// The watchdog: systemd sets $WATCHDOG_USEC (and $WATCHDOG_PID, the process meant) when the unit
// has WatchdogSec=; the service must send "WATCHDOG=1" more often than that (sd_watchdog_enabled
// (3) recommends every half interval).
//
// Move-only (owns the socket). send() may be called from one thread at a time.
#pragma once

#include <chrono>
#include <optional>
#include <string>
#include <string_view>

#include "base/expected.hpp"
#include "posix/unique_fd.hpp"

namespace gyrogate::posix {

class SystemdNotifier {
 public:
  // Disabled: no socket; send() does nothing.
  SystemdNotifier() = default;

  // From the environment: $NOTIFY_SOCKET, $WATCHDOG_USEC, $WATCHDOG_PID (a watchdog meant for
  // another process is ignored). Errors: a socket that cannot be created, a name too long for
  // sockaddr_un, a WATCHDOG_USEC that is not a positive number.
  [[nodiscard]] static Expected<SystemdNotifier> from_environment();
  // For a given socket name and watchdog interval (tests).
  [[nodiscard]] static Expected<SystemdNotifier> open(
      const std::string& socket_name, std::optional<std::chrono::microseconds> watchdog);

  SystemdNotifier(SystemdNotifier&&) noexcept = default;
  SystemdNotifier& operator=(SystemdNotifier&&) noexcept = default;

  [[nodiscard]] bool enabled() const { return fd_.get() >= 0; }
  // The unit's WatchdogSec= (none: no watchdog).
  [[nodiscard]] std::optional<std::chrono::microseconds> watchdog_interval() const {
    return watchdog_;
  }
  [[nodiscard]] const std::string& socket_name() const { return name_; }

  // Sends `message` (e.g. "READY=1") as one datagram. Done when disabled.
  [[nodiscard]] Status send(std::string_view message) const;

 private:
  UniqueFd fd_;
  std::string name_;
  std::optional<std::chrono::microseconds> watchdog_;
};

}  // namespace gyrogate::posix
