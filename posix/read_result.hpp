// The outcome of read(2) on a descriptor (a tty, a pseudo-terminal's master), as a value:
// data, nothing yet, the device gone, or an error with its errno. Pure; any thread.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

namespace gyrogate::posix {

enum class ReadStatus : std::uint8_t {
  kData,        // `bytes` (>= 1) bytes were written to the front of the caller's buffer
  kWouldBlock,  // nothing to read: none now (a non-blocking descriptor; wait for POLLIN /
                // EPOLLIN), or none came within the tty's read timeout (read again)
  kHangup,      // the device went away (the tty was hung up); final: reopen the path
  kError,       // anything else; error_number says what
};

// The mapping read() applies to the errno of a failed read(2): EAGAIN -> kWouldBlock;
// EIO (a hung-up tty, a pty whose other side closed), ENXIO and ENODEV (the driver's device is
// gone, e.g. an unplugged USB adapter) -> kHangup; anything else -> kError.
[[nodiscard]] ReadStatus read_status_from_errno(int error_number);

struct [[nodiscard]] ReadResult {
  ReadStatus status = ReadStatus::kWouldBlock;
  std::size_t bytes = 0;  // bytes read; > 0 only with kData
  int error_number = 0;   // errno with kError, and with kHangup when read(2) failed (0 when it
                          // returned end-of-file, which is what a hung-up tty does)

  [[nodiscard]] bool ok() const { return status == ReadStatus::kData; }
  [[nodiscard]] bool would_block() const { return status == ReadStatus::kWouldBlock; }
  [[nodiscard]] bool hangup() const { return status == ReadStatus::kHangup; }
  // "12 bytes", "no data", "device hung up (end of file)", "read failed: ...".
  [[nodiscard]] std::string message() const;
};

}  // namespace gyrogate::posix
