// Test support for the Modbus face: a free TCP port, raw sockets, and libmodbus clients with
// the helpers the tests use (read, write, the errno of a refused request). Header-only.
#pragma once

#include <arpa/inet.h>
#include <modbus/modbus.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <cstdint>
#include <cstring>
#include <memory>
#include <string_view>
#include <vector>

#include "posix/unique_fd.hpp"
#include "protocol/modbus_register_map.hpp"

namespace gyrogate::testing {

using Bytes = std::vector<std::uint8_t>;
inline constexpr int kIoTimeoutMs = 5000;  // bound of every wait; never reached when things work

inline std::uint16_t free_tcp_port() {
  posix::UniqueFd fd(::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0));
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  EXPECT_EQ(::bind(fd.get(), reinterpret_cast<sockaddr*>(&addr), sizeof addr), 0);
  socklen_t length = sizeof addr;
  EXPECT_EQ(::getsockname(fd.get(), reinterpret_cast<sockaddr*>(&addr), &length), 0);
  return ntohs(addr.sin_port);
}

inline posix::UniqueFd connect_raw(std::uint16_t port, const char* source = nullptr) {
  posix::UniqueFd fd(::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0));
  if (source != nullptr) {
    sockaddr_in local{};
    local.sin_family = AF_INET;
    ::inet_pton(AF_INET, source, &local.sin_addr);
    EXPECT_EQ(::bind(fd.get(), reinterpret_cast<sockaddr*>(&local), sizeof local), 0);
  }
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(port);
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  EXPECT_EQ(::connect(fd.get(), reinterpret_cast<sockaddr*>(&addr), sizeof addr), 0)
      << std::strerror(errno);
  return fd;
}

inline void send_all(int fd, const Bytes& bytes) {
  ASSERT_EQ(::send(fd, bytes.data(), bytes.size(), MSG_NOSIGNAL),
            static_cast<ssize_t>(bytes.size()));
}

// Exactly n bytes from `fd` (fewer when it closes or nothing comes within kIoTimeoutMs).
inline Bytes receive(int fd, std::size_t n) {
  Bytes out;
  while (out.size() < n) {
    pollfd p{fd, POLLIN, 0};
    if (::poll(&p, 1, kIoTimeoutMs) <= 0) break;
    std::array<std::uint8_t, 512> chunk{};
    const ssize_t got = ::recv(fd, chunk.data(), std::min(chunk.size(), n - out.size()), 0);
    if (got <= 0) break;
    out.insert(out.end(), chunk.begin(), chunk.begin() + got);
  }
  return out;
}

// True when the peer closed `fd` (end of file or reset) within kIoTimeoutMs * 2.
inline bool closed_by_peer(int fd) {
  for (;;) {
    pollfd p{fd, POLLIN, 0};
    if (::poll(&p, 1, 2 * kIoTimeoutMs) <= 0) return false;
    std::array<std::uint8_t, 256> chunk{};
    const ssize_t got = ::recv(fd, chunk.data(), chunk.size(), 0);
    if (got == 0 || (got < 0 && errno == ECONNRESET)) return true;
    if (got < 0) return false;
  }
}

// ---- libmodbus clients ----------------------------------------------------------------------

struct ModbusClientDeleter {
  void operator()(modbus_t* ctx) const {
    modbus_close(ctx);
    modbus_free(ctx);
  }
};
using ModbusClient = std::unique_ptr<modbus_t, ModbusClientDeleter>;

inline ModbusClient tcp_client(std::uint16_t port) {
  ModbusClient ctx(modbus_new_tcp("127.0.0.1", port));
  EXPECT_NE(ctx, nullptr);
  modbus_set_response_timeout(ctx.get(), kIoTimeoutMs / 1000, 0);
  EXPECT_EQ(modbus_connect(ctx.get()), 0) << modbus_strerror(errno);
  return ctx;
}

inline std::vector<std::uint16_t> read_input(modbus_t* ctx, int address, int count) {
  std::vector<std::uint16_t> r(static_cast<std::size_t>(count));
  EXPECT_EQ(modbus_read_input_registers(ctx, address, count, r.data()), count)
      << modbus_strerror(errno);
  return r;
}

inline std::vector<std::uint16_t> read_holding(modbus_t* ctx, int address, int count) {
  std::vector<std::uint16_t> r(static_cast<std::size_t>(count));
  EXPECT_EQ(modbus_read_registers(ctx, address, count, r.data()), count) << modbus_strerror(errno);
  return r;
}

// The errno of a request that must fail (0 if it succeeded).
inline int write_error(modbus_t* ctx, int address, std::vector<std::uint16_t> values) {
  errno = 0;
  const int rc =
      values.size() == 1
          ? modbus_write_register(ctx, address, values[0])
          : modbus_write_registers(ctx, address, static_cast<int>(values.size()), values.data());
  return rc < 0 ? errno : 0;
}

inline void write_ok(modbus_t* ctx, int address, std::vector<std::uint16_t> values) {
  const int e = write_error(ctx, address, values);
  ASSERT_EQ(e, 0) << modbus_strerror(e);
}

inline int read_input_error(modbus_t* ctx, int address, int count) {
  std::vector<std::uint16_t> r(static_cast<std::size_t>(std::max(count, 1)));
  errno = 0;
  return modbus_read_input_registers(ctx, address, count, r.data()) < 0 ? errno : 0;
}

inline int read_holding_error(modbus_t* ctx, int address, int count) {
  std::vector<std::uint16_t> r(static_cast<std::size_t>(std::max(count, 1)));
  errno = 0;
  return modbus_read_registers(ctx, address, count, r.data()) < 0 ? errno : 0;
}

inline std::uint16_t holding_address(std::string_view name) {
  const protocol::ModbusRegister* r =
      protocol::find_modbus_register(protocol::ModbusTable::kHoldingRegisters, name);
  EXPECT_NE(r, nullptr) << name;
  return r != nullptr ? r->address : 0;
}

}  // namespace gyrogate::testing
