// Linux termios2 (TCGETS2 / TCSETS2 with BOTHER): set and read a tty's bit rate as a number, so
// that rates without a B* constant in <termios.h> (for example 1 843 200) can be used.
//
// This header includes no system header on purpose: <asm/termbits.h>, which defines struct
// termios2, cannot be included together with glibc's <termios.h>. The two meet only through this
// interface, so a file may include this header and <termios.h>.
//
// Thread-safety: the functions keep no state; concurrent calls on the same fd race in the kernel
// like any two tcsetattr calls would.
#pragma once

#include <cstdint>

namespace gyrogate::gateway::termios2 {

// The speeds a tty reports through TCGETS2, in bit/s.
struct Speeds {
  std::uint32_t input_baud = 0;   // c_ispeed
  std::uint32_t output_baud = 0;  // c_ospeed
  bool custom = false;            // the CBAUD field is BOTHER (the rate is given as a number)
};

// TCGETS2 on `fd`. Returns 0 and fills `out`, or returns the errno (ENOTTY: not a tty, or a
// driver without termios2; EIO: the tty was hung up) and leaves `out` unchanged.
[[nodiscard]] int get_speeds(int fd, Speeds& out) noexcept;

// TCGETS2, then TCSETS2 with CBAUD and CIBAUD set to BOTHER and c_ispeed = c_ospeed = `baud`;
// every other field is kept. Takes effect at once (TCSANOW semantics). Returns 0 or the errno
// (ENOTTY: not a tty or no termios2 support; ENOSYS: an emulator without termios2, qemu-user
// 7.2; EINVAL: the driver refused the request). A driver
// may round the rate to what its clock divider can make: read it back with get_speeds().
// `baud` must be > 0 (0 would mean "hang up"): 0 returns EINVAL without an ioctl.
[[nodiscard]] int set_speed(int fd, std::uint32_t baud) noexcept;

}  // namespace gyrogate::gateway::termios2
