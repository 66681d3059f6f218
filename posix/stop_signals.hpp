// SIGINT and SIGTERM turned into a flag that a long loop looks at (a stream, a wait), instead of
// ending the process: the loop stops at its next look and the program ends as it chooses (exit
// code 0, its last words printed).
//
// The handlers are installed without SA_RESTART, so a blocked poll() or clock_nanosleep()
// returns with EINTR and the caller sees the flag at once. There is one flag per process; it is
// never reset. Thread-safety: the flag may be read from any thread; install from one thread.
#pragma once

#include <atomic>

#include "base/expected.hpp"

namespace gyrogate::posix {

// sigaction(SIGINT) and sigaction(SIGTERM) with a handler that sets stop_flag(). The Error names
// sigaction and the errno text.
[[nodiscard]] Status install_stop_signal_handlers();

// Set (true) once SIGINT or SIGTERM arrived after install_stop_signal_handlers().
[[nodiscard]] const std::atomic<bool>& stop_flag() noexcept;

}  // namespace gyrogate::posix
