// Waiting until one of up to two descriptors is readable (poll()), for the gateway's serial
// thread: the serial port and its NMT / SYNC socket, or (port closed) its wake-up eventfd and that
// socket. The descriptors stay the caller's; any thread (each call stands alone).
#pragma once

namespace gyrogate::posix {

struct Readiness {
  int ready = 0;        // > 0: descriptors with an event; 0: the timeout passed; < 0: poll() failed
  bool first = false;   // `first` has an event (readable, hang-up or error)
  bool second = false;  // `second` has an event
};

// Waits at most `timeout_ms` (0: a look without waiting) for `first` or `second` (-1: none) to be
// readable.
[[nodiscard]] Readiness wait_readable(int first, int second, int timeout_ms);

// Whether `fd` has bytes to read now (POLLIN; a hang-up or error without data is not).
[[nodiscard]] bool readable_now(int fd);

}  // namespace gyrogate::posix
