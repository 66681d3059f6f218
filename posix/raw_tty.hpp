// A terminal device opened for writing raw bytes at a standard bit rate: a real UART, or the
// slave of a pseudo-terminal someone else made. Blocking only in open(2) (O_NONBLOCK is set, so
// not even there for a modem's carrier); any thread.
#pragma once

#include <termios.h>

#include <cstdint>
#include <optional>
#include <string>

#include "base/expected.hpp"
#include "posix/unique_fd.hpp"

namespace gyrogate::posix {

// The termios speed constant (B9600, ..., B4000000) of a standard rate in bit/s, or nullopt for a
// rate <termios.h> has no constant for.
[[nodiscard]] std::optional<speed_t> termios_speed(std::uint32_t baud_bps);

// open(O_WRONLY | O_NOCTTY | O_CLOEXEC | O_NONBLOCK), then raw mode (cfmakeraw; 8N1, CLOCAL,
// CREAD, no RTS/CTS, no XON/XOFF) at baud_bps. Errors, `where` = path: the rate is not a standard
// one, open fails ("open(O_WRONLY | O_NOCTTY | O_CLOEXEC | O_NONBLOCK) failed: <errno text>"), it
// is not a terminal ("tcgetattr failed: ...: not a terminal (give a serial device or a pty
// slave)": a regular file is refused, nothing is created), cfsetspeed or tcsetattr fails.
[[nodiscard]] Expected<UniqueFd> open_raw_tty_for_writing(const std::string& path,
                                                          std::uint32_t baud_bps);

// open(O_RDONLY | O_NOCTTY | O_CLOEXEC | O_NONBLOCK) of a terminal that is watched, never read
// (a pty's slave, to see what its reader has not taken yet). Errors: `what` = "open('PATH',
// O_RDONLY | O_NOCTTY) failed: <errno text>", `where` empty.
[[nodiscard]] Expected<UniqueFd> open_tty_for_watching(const std::string& path);

// isatty(3): whether `fd` is a terminal (false for a pipe, a file, a closed descriptor).
[[nodiscard]] bool is_terminal(int fd) noexcept;

}  // namespace gyrogate::posix
