// A serial device (a UART behind /dev/ttyS*, /dev/ttyUSB*, /dev/ttyAMA*, or a pseudo-terminal
// slave /dev/pts/N) opened raw, for reading a gyro's datagrams. read() either never blocks or
// waits for the first byte at most SerialOptions::read_timeout_ds (see "Reading" below).
//
// Ownership: a SerialPort owns its file descriptor. It is move-only; the descriptor is closed
// exactly once, by the destructor (or the move assignment) of the object that owns it last. A
// moved-from port holds no descriptor (fd() == -1, is_open() false); read() and write() on it
// report kError with EBADF.
//
// Errors are values: open() returns an Error whose `where` names the device path and whose
// `what` names the failed call and the errno text. read() and write() return a status plus errno
// and never throw. Nothing here logs or keeps global state.
//
// Line settings: 8 data bits, parity none/even/odd, 1 or 2 stop bits, raw (no canonical
// processing, no echo, no signals, no CR/LF translation, no output processing), no flow control
// (neither XON/XOFF nor RTS/CTS), modem lines ignored (CLOCAL), bytes with framing or parity
// errors and breaks dropped (IGNPAR, IGNBRK; INPCK when parity is on), O_NOCTTY | O_CLOEXEC. The
// bit rate is set with termios2 (BOTHER), so any rate the driver can make works, standard or not;
// see baud_applied() for how to tell what the driver did.
//
// Reading: VMIN = 0 and VTIME = SerialOptions::read_timeout_ds. open() opens the device with
// O_NONBLOCK, so that open(2) cannot wait for a carrier before CLOCAL is set. With
// read_timeout_ds 0 the descriptor stays non-blocking and read() returns at once (kWouldBlock
// when nothing is there). With 1..255 open() clears O_NONBLOCK once the line is configured, and
// read() blocks until at least one byte is there (and returns what is there, without waiting for
// more) or until that many tenths of a second passed without a byte (kWouldBlock). The gateway's
// serial thread uses VMIN 0, VTIME 1 (Gateway::kSerialReadTimeout_ds): it waits in poll() on the
// port (and its NMT / SYNC socket) for at most as long, reads what poll() found, and so sees a
// stop request within 100 ms (gateway/serial_thread.hpp).
//
// Pseudo-terminals (checked on Linux 6.18): a pty accepts TCSETS2 with any BOTHER rate and
// reports it back unchanged although it moves bytes at memory speed; it keeps CSTOPB and PARODD
// but clears PARENB and forces CS8 (drivers/tty/pty.c), so on a pty parity reads back as none
// and framing_applied() is false when parity was requested.
//
// The device going away: when the other side of a pty closes, or a USB adapter is unplugged,
// the kernel hangs the tty up: poll/epoll report POLLHUP (with POLLIN and POLLERR) and read()
// returns ReadStatus::kHangup. The port stays hung up for good: close it (destroy the object)
// and open the path again, with a backoff (gateway/reconnect.hpp), until the device is back.
//
// Thread-safety: one thread may read while another writes; moving or destroying the port must
// not race with any other call on it.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>

#include "base/expected.hpp"
#include "posix/read_result.hpp"
#include "posix/unique_fd.hpp"
#include "protocol/serial_line.hpp"

namespace gyrogate::gateway {

// The line framing types shared with config/ (protocol/serial_line.hpp).
using protocol::Parity;
using protocol::StopBits;

struct SerialOptions {
  std::string path;              // e.g. "/dev/ttyUSB0", "/dev/pts/3"; must not be empty
  std::uint32_t baud = 921'600;  // bit/s, > 0; any rate the driver can make
  Parity parity = Parity::kNone;
  StopBits stop_bits = StopBits::kOne;
  // TIOCEXCL: further open() calls of the device fail with EBUSY, except for processes with
  // CAP_SYS_ADMIN (root), which the kernel lets through anyway.
  bool exclusive = false;
  // tcflush(TCIFLUSH) after configuring: drop bytes that arrived before the port was opened
  // (with a pty: what was written to the master while no one had the slave open).
  bool discard_pending_input = true;
  // false: set the rate with plain termios only, at the nearest standard rate (see
  // nearest_standard_baud); baud_applied() then tells whether that is the requested rate.
  // open() takes this path by itself when the driver refuses termios2 (ENOTTY or EINVAL).
  bool allow_termios2 = true;
  // 0: read() never blocks (O_NONBLOCK). 1..255: read() waits until at least one byte arrived
  // (and returns what is there, without waiting for more) or this many tenths of a second
  // passed without any byte (kWouldBlock). The tty driver keeps the timer (VMIN 0, VTIME n).
  std::uint8_t read_timeout_ds = 0;
};

// The settings as the driver reports them after open() configured the line (tcgetattr and
// TCGETS2 read back). tcsetattr succeeds when any part of a request was applied, so these, not
// the options, say what the line really does.
struct LineSettings {
  std::uint32_t baud = 0;  // output rate in bit/s
  Parity parity = Parity::kNone;
  StopBits stop_bits = StopBits::kOne;
  int data_bits = 8;
  bool raw = false;           // every raw-mode flag listed above is as open() set it
  bool via_termios2 = false;  // the rate was set and read back with termios2
};

// The standard rate (a B* constant of <termios.h>, 50 ... 4 000 000 bit/s) nearest to `baud`;
// the lower one on a tie. The fallback when termios2 cannot be used.
[[nodiscard]] std::uint32_t nearest_standard_baud(std::uint32_t baud);

// The termios flag words open() writes (plain integers so that this header needs no
// <termios.h>; compare them with the constants of <termios.h>).
struct TermiosWords {
  std::uint32_t iflag = 0;
  std::uint32_t oflag = 0;
  std::uint32_t cflag = 0;  // without the rate bits (CBAUD/CIBAUD are kept from `current`)
  std::uint32_t lflag = 0;
  std::uint8_t vmin = 0;
  std::uint8_t vtime = 0;
};

// `current` (as tcgetattr read it) changed to the raw 8-bit line of `options` described above.
// Pure: what open() applies, exposed so that a test can see the request even where a driver
// (a pty) drops part of it.
[[nodiscard]] TermiosWords raw_line_termios(const SerialOptions& options, TermiosWords current);

using posix::read_status_from_errno;
using posix::ReadResult;
using posix::ReadStatus;

enum class WriteStatus : std::uint8_t {
  kWritten,     // `bytes` (>= 1, maybe fewer than given) bytes were queued for sending
  kWouldBlock,  // the output queue is full: wait for POLLOUT. A pty whose master closed also
                // answers EAGAIN here, so a write does not detect a hangup: read() does.
  kHangup,      // EIO / ENXIO / ENODEV: the device went away
  kError,
};

struct [[nodiscard]] WriteResult {
  WriteStatus status = WriteStatus::kWouldBlock;
  std::size_t bytes = 0;
  int error_number = 0;

  [[nodiscard]] bool ok() const { return status == WriteStatus::kWritten; }
  [[nodiscard]] std::string message() const;
};

class SerialPort {
 public:
  // Opens and configures `options.path` (see the file comment). Fails when an option is out of
  // range, when open(2) fails (ENOENT: no such device, e.g. unplugged; EACCES: permission;
  // EBUSY: opened elsewhere with TIOCEXCL), when the file is not a terminal (tcgetattr: ENOTTY),
  // or when configuring it fails. The Error's `where` is "serial port '<path>'"; `what` names
  // the call and the errno text.
  [[nodiscard]] static Expected<SerialPort> open(const SerialOptions& options);

  SerialPort(const SerialPort&) = delete;
  SerialPort& operator=(const SerialPort&) = delete;
  SerialPort(SerialPort&& other) noexcept = default;
  SerialPort& operator=(SerialPort&& other) noexcept =
      default;  // closes the descriptor it held before
  ~SerialPort() = default;

  // Reads what is available, up to buffer.size() bytes. Never blocks when
  // options().read_timeout_ds is 0; otherwise waits for the first byte at most that long and
  // gives kWouldBlock when none came. An empty buffer gives kData with 0 bytes without a system
  // call. EINTR is retried.
  ReadResult read(std::span<std::uint8_t> buffer);
  // Queues up to bytes.size() bytes for sending; never blocks. EINTR is retried.
  WriteResult write(std::span<const std::uint8_t> bytes);

  // The descriptor, for poll/epoll: on POLLIN, POLLHUP or POLLERR call read(), which tells data
  // from hangup. Still owned by the port.
  [[nodiscard]] int fd() const noexcept { return fd_.get(); }
  [[nodiscard]] bool is_open() const noexcept { return fd_.valid(); }
  [[nodiscard]] const std::string& path() const noexcept { return options_.path; }
  [[nodiscard]] const SerialOptions& options() const noexcept { return options_; }
  // What the driver reported after configuration (read back once, by open()).
  [[nodiscard]] const LineSettings& applied() const noexcept { return applied_; }
  // The driver reports the requested rate exactly. False when the plain-termios fallback had to
  // round to a standard rate, or when the driver rounded the rate itself. True on a pty, which
  // reports any rate (and ignores it).
  [[nodiscard]] bool baud_applied() const noexcept { return applied_.baud == options_.baud; }
  // Parity, stop bits and data bits read back as requested (false on a pty with parity on).
  [[nodiscard]] bool framing_applied() const noexcept;
  // The device is a Unix 98 pseudo-terminal slave (/dev/pts/N): rate and parity mean nothing.
  [[nodiscard]] bool is_pseudo_terminal() const noexcept { return pseudo_terminal_; }

 private:
  SerialPort(int fd, SerialOptions options, LineSettings applied, bool pseudo_terminal) noexcept;

  posix::UniqueFd fd_;
  SerialOptions options_;
  LineSettings applied_;
  bool pseudo_terminal_ = false;
};

}  // namespace gyrogate::gateway
