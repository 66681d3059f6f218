#include "posix/raw_tty.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <array>
#include <cerrno>

#include "posix/errno_text.hpp"

namespace gyrogate::posix {
namespace {

struct StandardRate {
  std::uint32_t baud_bps;
  speed_t speed;
};

constexpr std::array<StandardRate, 30> kStandardRates = {{
    {50, B50},           {75, B75},           {110, B110},         {134, B134},
    {150, B150},         {200, B200},         {300, B300},         {600, B600},
    {1200, B1200},       {1800, B1800},       {2400, B2400},       {4800, B4800},
    {9600, B9600},       {19200, B19200},     {38400, B38400},     {57600, B57600},
    {115200, B115200},   {230400, B230400},   {460800, B460800},   {500000, B500000},
    {576000, B576000},   {921600, B921600},   {1000000, B1000000}, {1152000, B1152000},
    {1500000, B1500000}, {2000000, B2000000}, {2500000, B2500000}, {3000000, B3000000},
    {3500000, B3500000}, {4000000, B4000000},
}};

Error call_failed(const std::string& where, const std::string& call, int error_number) {
  return Error{where, call + " failed: " + describe_errno(error_number)};
}

}  // namespace

std::optional<speed_t> termios_speed(std::uint32_t baud_bps) {
  for (const StandardRate& r : kStandardRates) {
    if (r.baud_bps == baud_bps) return r.speed;
  }
  return std::nullopt;
}

Expected<UniqueFd> open_raw_tty_for_writing(const std::string& path, std::uint32_t baud_bps) {
  const std::optional<speed_t> speed = termios_speed(baud_bps);
  if (!speed) {
    return Error{path, "baud rate " + std::to_string(baud_bps) +
                           " is not a standard termios rate (e.g. 115200, 460800, 921600, "
                           "1000000, 2000000)"};
  }
  UniqueFd fd(::open(path.c_str(), O_WRONLY | O_NOCTTY | O_CLOEXEC | O_NONBLOCK));
  if (!fd.valid()) {
    return call_failed(path, "open(O_WRONLY | O_NOCTTY | O_CLOEXEC | O_NONBLOCK)", errno);
  }
  termios t{};
  if (::tcgetattr(fd.get(), &t) != 0) {
    const int e = errno;
    return Error{path,
                 "tcgetattr failed: " + describe_errno(e) +
                     (e == ENOTTY ? ": not a terminal (give a serial device or a pty slave)" : "")};
  }
  ::cfmakeraw(&t);
  t.c_cflag |= CLOCAL | CREAD;
  t.c_cflag &= ~static_cast<tcflag_t>(CRTSCTS | CSTOPB | PARENB);
  t.c_iflag &= ~static_cast<tcflag_t>(IXON | IXOFF | IXANY);
  if (::cfsetispeed(&t, *speed) != 0 || ::cfsetospeed(&t, *speed) != 0) {
    return call_failed(path, "cfsetspeed(" + std::to_string(baud_bps) + ")", errno);
  }
  if (::tcsetattr(fd.get(), TCSANOW, &t) != 0) {
    return call_failed(path, "tcsetattr(raw, " + std::to_string(baud_bps) + " bit/s)", errno);
  }
  return fd;
}

Expected<UniqueFd> open_tty_for_watching(const std::string& path) {
  UniqueFd fd(::open(path.c_str(), O_RDONLY | O_NOCTTY | O_CLOEXEC | O_NONBLOCK));
  if (!fd.valid()) return call_failed("", "open('" + path + "', O_RDONLY | O_NOCTTY)", errno);
  return fd;
}

bool is_terminal(int fd) noexcept { return ::isatty(fd) == 1; }

}  // namespace gyrogate::posix
