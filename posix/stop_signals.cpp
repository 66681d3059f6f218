#include "posix/stop_signals.hpp"

#include <signal.h>  // NOLINT(modernize-deprecated-headers): sigaction

#include <cerrno>

#include "posix/errno_text.hpp"

namespace gyrogate::posix {
namespace {

std::atomic<bool> g_stop{false};
static_assert(std::atomic<bool>::is_always_lock_free, "the signal handler stores to it");

extern "C" void on_stop_signal(int /*signal*/) { g_stop.store(true); }

}  // namespace

Status install_stop_signal_handlers() {
  struct sigaction action {};
  action.sa_handler = on_stop_signal;
  sigemptyset(&action.sa_mask);
  action.sa_flags = 0;
  for (const int signal_number : {SIGINT, SIGTERM}) {
    if (::sigaction(signal_number, &action, nullptr) != 0) {
      return Error{"sigaction",
                   "cannot install the SIGINT/SIGTERM handler: " + describe_errno(errno)};
    }
  }
  return Done{};
}

const std::atomic<bool>& stop_flag() noexcept { return g_stop; }

}  // namespace gyrogate::posix
