// Where a simulated gyro's frames go: an existing serial device (a real UART, or the slave of a
// pseudo-terminal someone else made), or a pseudo-terminal pair this object creates, whose slave
// a reader (the gateway) opens as if it were the gyro's serial port.
//
// Ownership: a FrameStream owns its descriptors and, for a pty with a link, the symbolic link. It
// is move-only; close() or the destructor of the object that owns it last closes them exactly
// once and removes the link if it still points to this pty's slave (a newer pty may have taken it
// over). A moved-from or closed stream has fd() == -1; writing to it is an error (EBADF).
//
// Errors are values: Error::where names the device path (the link for a pty, "pseudo-terminal"
// when it has none), Error::what the failed call and the errno text, e.g.
//   "/dev/ttyUSB9: open(O_WRONLY | O_NOCTTY | O_CLOEXEC | O_NONBLOCK) failed: No such file or
//    directory (ENOENT)"
//
// Waiting: writes never block in the kernel (the descriptor is O_NONBLOCK); when the device's
// buffer is full, write_all() waits with poll() for POLLOUT, in chunks of kWaitChunk, so that a
// stop flag (set by a SIGINT/SIGTERM handler) is seen within one chunk, and gives up only when
// WaitOptions::stall_timeout passes without a byte accepted. A pty keeps about 16 KiB that
// nobody has read (Linux 6.18; other kernels differ); past that the writer waits for a reader.
//
// Thread-safety: one thread at a time per object. A stop flag may be set from any thread or a
// signal handler.
#pragma once

#include <atomic>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string>

#include "base/expected.hpp"
#include "posix/pty_pair.hpp"
#include "posix/raw_tty.hpp"
#include "posix/unique_fd.hpp"

namespace gyrogate::calib {

// Longest single wait inside write_all() and drain() before the stop flag is looked at again.
inline constexpr std::chrono::milliseconds kWaitChunk{100};

// The termios speed constant of a standard rate in bit/s (posix/raw_tty.hpp).
using posix::termios_speed;

struct WaitOptions {
  // When not null and true: stop waiting (write_all() reports stopped, drain() kStopped). Read
  // between writes and after each wait chunk; never written here.
  const std::atomic<bool>* stop = nullptr;
  // Give up with an Error when the device takes no byte (write_all) or the reader takes no byte
  // (drain) for this long. nullopt: wait as long as it takes (until the stop flag).
  std::optional<std::chrono::milliseconds> stall_timeout;
};

struct WriteProgress {
  std::size_t bytes_written = 0;  // from the start of the span; all of it unless stopped
  bool stopped = false;           // the stop flag was seen before every byte was written
};

enum class DrainEnd : std::uint8_t { kDrained, kStopped };

class FrameStream {
 public:
  // Opens an existing terminal device for writing: open(O_WRONLY | O_NOCTTY | O_CLOEXEC |
  // O_NONBLOCK) (O_NONBLOCK so that open() does not wait for a modem's carrier and writes report
  // a full buffer instead of blocking), then raw mode (cfmakeraw; 8N1, CLOCAL, CREAD, no RTS/CTS,
  // no XON/XOFF) at baud_bps through plain termios (posix::open_raw_tty_for_writing). Errors: the
  // rate is not a standard one (see termios_speed), the path does not exist or cannot be opened, it
  // is not a terminal (tcgetattr fails with ENOTTY: a regular file is refused, nothing is created),
  // tcsetattr fails.
  [[nodiscard]] static Expected<FrameStream> open_tty(const std::string& path,
                                                      std::uint32_t baud_bps);

  // Creates a pseudo-terminal pair (posix::PtyPair: raw mode set through the master, the master
  // O_NONBLOCK, the link made and owned as that class says). The slave is
  // also opened here (O_RDONLY | O_NOCTTY | O_NONBLOCK, never read) so that drain() can see
  // what the reader has not taken yet, and so the pty stays the same tty across the reader's
  // reconnects. If link_path is not empty, a symbolic link link_path -> /dev/pts/N is made
  // (through a temporary name and rename(), replacing an older symlink at once); any other kind
  // of file at link_path is an error and is left alone.
  [[nodiscard]] static Expected<FrameStream> create_pty(const std::string& link_path);

  FrameStream(const FrameStream&) = delete;
  FrameStream& operator=(const FrameStream&) = delete;
  FrameStream(FrameStream&& other) noexcept = default;
  FrameStream& operator=(FrameStream&& other) noexcept = default;  // closes what it held before
  ~FrameStream() = default;

  // The descriptor written to (tty, or the pty master); -1 when closed.
  [[nodiscard]] int fd() const noexcept;
  [[nodiscard]] bool is_pty() const noexcept { return pty_slave_.valid(); }
  // The path a reader opens: the tty path, the link of a pty, or the slave path of a pty
  // without a link.
  [[nodiscard]] const std::string& path() const noexcept;
  // "/dev/pts/N" of a pty; empty for a tty.
  [[nodiscard]] const std::string& slave_path() const noexcept;

  // Writes all of `bytes`, waiting for room as the top of this file says. Errors: a failed
  // write() or poll() (EIO when the device hung up, e.g. the master of a --stream pty closed),
  // a device that hung up while full, no room within wait.stall_timeout (the message says how
  // many bytes were written). Without an error: all bytes written, or stopped.
  [[nodiscard]] Expected<WriteProgress> write_all(std::span<const std::uint8_t> bytes,
                                                  const WaitOptions& wait);

  // Waits until what was written has left: for a pty, until the reader has read every byte
  // (checked every 10 ms, as no event says so, and taken as done once the slave's queue has
  // stayed empty for 100 ms: the kernel shows it empty for a moment while the last bytes are
  // still on their way); for a tty, tcdrain() (the UART sent it). A pty whose slave was never
  // opened by anyone waits for a reader to come. Errors: the reader took nothing for
  // wait.stall_timeout (pty), tcdrain() failed (tty). Closing the master before the reader has
  // read everything would drop what is left: the kernel hangs the slave up and flushes it.
  [[nodiscard]] Expected<DrainEnd> drain(const WaitOptions& wait);

  // Closes the descriptors and removes the link (see above). Idempotent.
  void close() noexcept;

 private:
  FrameStream() = default;

  posix::UniqueFd tty_;                // a tty: the descriptor written to
  std::optional<posix::PtyPair> pty_;  // a pty: the pair (master written to, link owned)
  posix::UniqueFd pty_slave_;          // pty only: our own, never-read descriptor of the slave
  std::string tty_path_;
};

}  // namespace gyrogate::calib
