#include "gateway/serial_port.hpp"

#include <fcntl.h>
#include <linux/major.h>
#include <poll.h>
#include <sys/ioctl.h>
#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <termios.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <cstdlib>
#include <utility>

#include "gateway/termios2.hpp"
#include "posix/errno_text.hpp"
#include "posix/unique_fd.hpp"

namespace gyrogate::gateway {
namespace {

struct StandardRate {
  speed_t code;
  std::uint32_t baud;
};

// Every B* rate of glibc's <termios.h> on Linux, ascending.
constexpr std::array<StandardRate, 30> kStandardRates = {{
    {B50, 50},           {B75, 75},           {B110, 110},         {B134, 134},
    {B150, 150},         {B200, 200},         {B300, 300},         {B600, 600},
    {B1200, 1200},       {B1800, 1800},       {B2400, 2400},       {B4800, 4800},
    {B9600, 9600},       {B19200, 19200},     {B38400, 38400},     {B57600, 57600},
    {B115200, 115200},   {B230400, 230400},   {B460800, 460800},   {B500000, 500000},
    {B576000, 576000},   {B921600, 921600},   {B1000000, 1000000}, {B1152000, 1152000},
    {B1500000, 1500000}, {B2000000, 2000000}, {B2500000, 2500000}, {B3000000, 3000000},
    {B3500000, 3500000}, {B4000000, 4000000},
}};

speed_t standard_code(std::uint32_t baud) {
  for (const StandardRate& r : kStandardRates) {
    if (r.baud == baud) return r.code;
  }
  return B0;
}

std::uint32_t baud_of_code(speed_t code) {
  for (const StandardRate& r : kStandardRates) {
    if (r.code == code) return r.baud;
  }
  return 0;
}

Error port_error(const std::string& path, std::string what) {
  return Error{"serial port '" + path + "'", std::move(what)};
}

Error syscall_error(const std::string& path, const std::string& call, int error_number,
                    const std::string& hint = {}) {
  std::string what = call + " failed: " + posix::describe_errno(error_number);
  if (!hint.empty()) what += ": " + hint;
  return port_error(path, std::move(what));
}

TermiosWords words_of(const termios& t) {
  return TermiosWords{t.c_iflag, t.c_oflag, t.c_cflag, t.c_lflag, t.c_cc[VMIN], t.c_cc[VTIME]};
}

void put_words(const TermiosWords& w, termios& t) {
  t.c_iflag = w.iflag;
  t.c_oflag = w.oflag;
  t.c_cflag = w.cflag;
  t.c_lflag = w.lflag;
  t.c_cc[VMIN] = w.vmin;
  t.c_cc[VTIME] = w.vtime;
}

LineSettings settings_of(const termios& t) {
  LineSettings s;
  if ((t.c_cflag & PARENB) != 0) {
    s.parity = (t.c_cflag & PARODD) != 0 ? Parity::kOdd : Parity::kEven;
  }
  s.stop_bits = (t.c_cflag & CSTOPB) != 0 ? StopBits::kTwo : StopBits::kOne;
  switch (t.c_cflag & CSIZE) {
    case CS5:
      s.data_bits = 5;
      break;
    case CS6:
      s.data_bits = 6;
      break;
    case CS7:
      s.data_bits = 7;
      break;
    default:
      s.data_bits = 8;
      break;
  }
  return s;
}

// The raw-mode part of the request is in effect (framing is judged separately, by
// framing_applied(), because a pty rewrites PARENB and CSIZE).
bool raw_as_requested(const TermiosWords& want, const TermiosWords& got) {
  constexpr std::uint32_t kControl = CLOCAL | CREAD | CRTSCTS;
  return want.iflag == got.iflag && want.oflag == got.oflag && want.lflag == got.lflag &&
         want.vmin == got.vmin && want.vtime == got.vtime &&
         (want.cflag & kControl) == (got.cflag & kControl);
}

bool is_unix98_pty_slave(int fd) {
  struct stat st {};
  if (::fstat(fd, &st) != 0 || !S_ISCHR(st.st_mode)) return false;
  const unsigned int major_number = major(st.st_rdev);
  return major_number >= UNIX98_PTY_SLAVE_MAJOR &&
         major_number < UNIX98_PTY_SLAVE_MAJOR + UNIX98_PTY_MAJOR_COUNT;
}

WriteStatus write_status_from_errno(int error_number) {
  switch (read_status_from_errno(error_number)) {
    case ReadStatus::kWouldBlock:
      return WriteStatus::kWouldBlock;
    case ReadStatus::kHangup:
      return WriteStatus::kHangup;
    default:
      return WriteStatus::kError;
  }
}

}  // namespace

std::uint32_t nearest_standard_baud(std::uint32_t baud) {
  std::uint32_t best = kStandardRates.front().baud;
  for (const StandardRate& r : kStandardRates) {
    const auto distance = [baud](std::uint32_t rate) {
      return rate > baud ? rate - baud : baud - rate;
    };
    if (distance(r.baud) < distance(best)) best = r.baud;
  }
  return best;
}

TermiosWords raw_line_termios(const SerialOptions& options, TermiosWords current) {
  TermiosWords w = current;
  // Input: no break or parity marking, no CR/LF translation, no stripping, no XON/XOFF.
  // Bytes received with a framing or parity error, and breaks, are dropped (IGNPAR, IGNBRK):
  // the frame decoder then sees a short frame and resynchronises on its checksum.
  w.iflag &= ~static_cast<std::uint32_t>(BRKINT | PARMRK | ISTRIP | INLCR | IGNCR | ICRNL | IXON |
                                         IXOFF | IXANY | IMAXBEL | IUCLC | INPCK);
  w.iflag |= IGNPAR | IGNBRK;
  if (options.parity != Parity::kNone) w.iflag |= INPCK;
  w.oflag &= ~static_cast<std::uint32_t>(OPOST);
  w.lflag &= ~static_cast<std::uint32_t>(ECHO | ECHONL | ECHOE | ECHOK | ICANON | ISIG | IEXTEN);
  // Control: 8 data bits, parity and stop bits as asked, receiver on, modem lines ignored (an
  // RS422 adapter has no carrier detect), no RTS/CTS. The rate bits stay as they are.
  w.cflag &= ~static_cast<std::uint32_t>(CSIZE | PARENB | PARODD | CMSPAR | CSTOPB | CRTSCTS);
  w.cflag |= CS8 | CREAD | CLOCAL;
  if (options.parity == Parity::kEven) w.cflag |= PARENB;
  if (options.parity == Parity::kOdd) w.cflag |= PARENB | PARODD;
  if (options.stop_bits == StopBits::kTwo) w.cflag |= CSTOPB;
  // read() returns at once with what is there (O_NONBLOCK makes an empty read EAGAIN), or, on a
  // blocking descriptor, as soon as one byte is there or after VTIME tenths of a second.
  w.vmin = 0;
  w.vtime = options.read_timeout_ds;
  return w;
}

std::string WriteResult::message() const {
  switch (status) {
    case WriteStatus::kWritten:
      return std::to_string(bytes) + " bytes written";
    case WriteStatus::kWouldBlock:
      return "output queue full";
    case WriteStatus::kHangup:
      return "device hung up: " + posix::describe_errno(error_number);
    case WriteStatus::kError:
      break;
  }
  return "write failed: " + posix::describe_errno(error_number);
}

Expected<SerialPort> SerialPort::open(const SerialOptions& options) {
  const std::string& path = options.path;
  if (path.empty()) return port_error(path, "the device path is empty");
  if (options.baud == 0) {
    return port_error(path, "baud is 0, must be > 0 bit/s (0 would hang the line up)");
  }
  if (options.stop_bits != StopBits::kOne && options.stop_bits != StopBits::kTwo) {
    return port_error(path, "stop_bits is " + std::to_string(static_cast<int>(options.stop_bits)) +
                                ", must be 1 or 2");
  }
  if (options.parity != Parity::kNone && options.parity != Parity::kEven &&
      options.parity != Parity::kOdd) {
    return port_error(path, "parity is " + std::to_string(static_cast<int>(options.parity)) +
                                ", must be none, even or odd");
  }

  posix::UniqueFd fd(::open(path.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC));
  if (fd.get() < 0) {
    const int e = errno;
    std::string hint;
    if (e == ENOENT) hint = "no such device (not plugged in?)";
    if (e == EBUSY) hint = "the device is held open with exclusive access (TIOCEXCL)";
    if (e == EACCES || e == EPERM) {
      hint =
          "permission denied: the user running gyrogate needs read and write access (for "
          "example membership of the device's group, often dialout)";
    }
    return syscall_error(path, "open(O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC)", e, hint);
  }
  if (options.exclusive && ::ioctl(fd.get(), TIOCEXCL) != 0) {
    return syscall_error(path, "ioctl(TIOCEXCL)", errno);
  }

  termios t{};
  if (::tcgetattr(fd.get(), &t) != 0) {
    const int e = errno;
    return syscall_error(path, "tcgetattr", e, e == ENOTTY ? "not a terminal device" : "");
  }
  const TermiosWords requested = raw_line_termios(options, words_of(t));
  put_words(requested, t);

  const auto set_standard_rate = [&]() -> Status {
    const speed_t code = standard_code(nearest_standard_baud(options.baud));
    if (::cfsetispeed(&t, code) != 0 || ::cfsetospeed(&t, code) != 0) {
      return syscall_error(path, "cfsetspeed", errno);
    }
    if (::tcsetattr(fd.get(), TCSANOW, &t) != 0) {
      return syscall_error(path, "tcsetattr(TCSANOW)", errno);
    }
    return Done{};
  };

  bool via_termios2 = false;
  if (options.allow_termios2) {
    if (::tcsetattr(fd.get(), TCSANOW, &t) != 0) {
      return syscall_error(path, "tcsetattr(TCSANOW)", errno);
    }
    const int e = termios2::set_speed(fd.get(), options.baud);
    if (e == 0) {
      via_termios2 = true;
    } else if (e != ENOTTY && e != EINVAL && e != ENOSYS) {
      // ENOSYS: no termios2 at all; Linux has it since 2.6.20, but qemu-user 7.2 (the arm64
      // suite's emulator) answers the ioctl so. Like ENOTTY: the nearest standard rate.
      return syscall_error(
          path, "ioctl(TCSETS2) with BOTHER at " + std::to_string(options.baud) + " bit/s", e);
    }
  }
  if (!via_termios2) {
    if (Status s = set_standard_rate(); !s.ok()) return s.error();
  }

  // Read back what the driver made of it.
  termios back{};
  if (::tcgetattr(fd.get(), &back) != 0) return syscall_error(path, "tcgetattr", errno);
  LineSettings applied = settings_of(back);
  applied.raw = raw_as_requested(requested, words_of(back));
  termios2::Speeds speeds;
  if (via_termios2 && termios2::get_speeds(fd.get(), speeds) == 0) {
    applied.baud = speeds.output_baud;
    applied.via_termios2 = true;
  } else {
    applied.baud = baud_of_code(::cfgetospeed(&back));
  }

  if (options.discard_pending_input && ::tcflush(fd.get(), TCIFLUSH) != 0) {
    return syscall_error(path, "tcflush(TCIFLUSH)", errno);
  }
  if (options.read_timeout_ds > 0) {
    const int flags = ::fcntl(fd.get(), F_GETFL);
    if (flags < 0 || ::fcntl(fd.get(), F_SETFL, flags & ~O_NONBLOCK) != 0) {
      return syscall_error(path, "fcntl(F_SETFL) clearing O_NONBLOCK", errno);
    }
  }
  const bool pty = is_unix98_pty_slave(fd.get());
  return SerialPort(fd.release(), options, applied, pty);
}

SerialPort::SerialPort(int fd, SerialOptions options, LineSettings applied,
                       bool pseudo_terminal) noexcept
    : fd_(fd), options_(std::move(options)), applied_(applied), pseudo_terminal_(pseudo_terminal) {}

bool SerialPort::framing_applied() const noexcept {
  return applied_.parity == options_.parity && applied_.stop_bits == options_.stop_bits &&
         applied_.data_bits == 8;
}

ReadResult SerialPort::read(std::span<std::uint8_t> buffer) {
  if (fd_.get() < 0) return ReadResult{ReadStatus::kError, 0, EBADF};
  if (buffer.empty()) return ReadResult{ReadStatus::kData, 0, 0};
  for (;;) {
    const ssize_t n = ::read(fd_.get(), buffer.data(), buffer.size());
    if (n > 0) return ReadResult{ReadStatus::kData, static_cast<std::size_t>(n), 0};
    if (n == 0) {
      // End of file: a hung-up tty. With VMIN = 0 a kernel may also return 0 for "no data"
      // (Linux 6.18 answers EAGAIN because of O_NONBLOCK; a blocking descriptor returns 0 when
      // VTIME passed without a byte); poll tells the two apart.
      pollfd p{fd_.get(), POLLIN, 0};
      const int r = ::poll(&p, 1, 0);
      if (r > 0 && (p.revents & (POLLHUP | POLLERR | POLLNVAL)) != 0) {
        return ReadResult{ReadStatus::kHangup, 0, 0};
      }
      return ReadResult{ReadStatus::kWouldBlock, 0, 0};
    }
    const int e = errno;
    if (e == EINTR) continue;
    return ReadResult{read_status_from_errno(e), 0, e};
  }
}

WriteResult SerialPort::write(std::span<const std::uint8_t> bytes) {
  if (fd_.get() < 0) return WriteResult{WriteStatus::kError, 0, EBADF};
  if (bytes.empty()) return WriteResult{WriteStatus::kWritten, 0, 0};
  for (;;) {
    const ssize_t n = ::write(fd_.get(), bytes.data(), bytes.size());
    if (n >= 0) return WriteResult{WriteStatus::kWritten, static_cast<std::size_t>(n), 0};
    const int e = errno;
    if (e == EINTR) continue;
    return WriteResult{write_status_from_errno(e), 0, e};
  }
}

}  // namespace gyrogate::gateway
