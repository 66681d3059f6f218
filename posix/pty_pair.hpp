// A pseudo-terminal pair standing in for a serial device: a test or the simulator writes gyro
// datagrams into the master, and the gateway opens the slave path as if it were /dev/ttyUSB0.
//
// Ownership: a PtyPair owns the master descriptor (and the optional symlink). It is move-only;
// the master is closed exactly once, by close() or by the destructor of the object that owns it
// last. A moved-from or closed pair has master_fd() == -1.
//
// What the kernel does (Linux 6.18, Unix 98 ptys):
// - termios requests on the master descriptor act on the slave (drivers/tty/tty_ioctl.c), so
//   open() puts the line in raw mode (cfmakeraw) through the master: a pty starts canonical with
//   echo, which would eat and translate bytes such as 0x0D, 0x0A, 0x11, 0x13 and echo them back.
//   The setting lasts while the master is open, across openings of the slave.
// - Bytes written into the master while nobody has the slave open are kept (about 11 KiB, then
//   the master's write gives EAGAIN) and delivered to the next reader of the slave, unless that
//   reader flushes its input (SerialOptions::discard_pending_input).
// - Closing the master hangs the slave up: every open slave descriptor polls POLLIN | POLLERR |
//   POLLHUP and read() returns 0 (end of file); the slave path disappears at once (opening it
//   gives ENOENT).
// - When the last slave descriptor closes, the master polls POLLHUP and its read() fails with
//   EIO until the slave is opened again; its write() still succeeds (the bytes are kept).
//
// Thread-safety: write_all() and read() may run in different threads; close(), moving and
// destroying must not race with any other call.
#pragma once

#include <chrono>
#include <cstdint>
#include <span>
#include <string>

#include "base/expected.hpp"
#include "posix/read_result.hpp"

namespace gyrogate::posix {

struct PtyPairOptions {
  // If not empty: a symbolic link at this path to the slave, created by open() (replacing an
  // older symlink there; any other kind of file there is an error) and removed by close() if it
  // still points to this pair's slave. It gives a stable device path across re-created pairs,
  // the way a udev rule gives a USB adapter a stable name.
  std::string link_path;
};

class PtyPair {
 public:
  // posix_openpt(O_RDWR | O_NOCTTY | O_CLOEXEC), grantpt, unlockpt, ptsname_r, raw mode, master
  // O_NONBLOCK. The Error names the failed call and the errno text.
  [[nodiscard]] static Expected<PtyPair> open(const PtyPairOptions& options = {});

  PtyPair(const PtyPair&) = delete;
  PtyPair& operator=(const PtyPair&) = delete;
  PtyPair(PtyPair&& other) noexcept;
  PtyPair& operator=(PtyPair&& other) noexcept;  // closes the pair it held before
  ~PtyPair();

  // The master descriptor (non-blocking), for poll; still owned here. -1 once closed.
  [[nodiscard]] int master_fd() const noexcept { return master_fd_; }
  [[nodiscard]] bool is_open() const noexcept { return master_fd_ >= 0; }
  // "/dev/pts/N"; exists while the master is open.
  [[nodiscard]] const std::string& slave_path() const noexcept { return slave_path_; }
  // The path a serial port should open: link_path if one was asked for, else slave_path().
  [[nodiscard]] const std::string& device_path() const noexcept;

  // Writes all of `bytes` into the master (towards the slave's reader), waiting with poll for
  // room when the pty's buffer is full, at most `timeout` per wait. Fails on a write error, on
  // a closed pair, or when no room came within `timeout` (nobody is reading the slave).
  [[nodiscard]] Status write_all(std::span<const std::uint8_t> bytes,
                                 std::chrono::milliseconds timeout);

  // Reads what the slave side wrote, without blocking. kHangup with EIO while no slave
  // descriptor is open (after one was opened); kError with EBADF on a closed pair.
  ReadResult read(std::span<std::uint8_t> buffer);

  // Closes the master (the "unplug"): slaves see a hangup; removes the symlink. Idempotent.
  void close() noexcept;

 private:
  PtyPair(int master_fd, std::string slave_path, std::string link_path) noexcept;

  int master_fd_ = -1;
  std::string slave_path_;
  std::string link_path_;
};

}  // namespace gyrogate::posix
