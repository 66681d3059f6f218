// IPv4 addresses and networks as the settings write them (modbus.tcp_bind, modbus.allow), and
// the allow-list check the Modbus TCP server makes when a client connects.
//
// Syntax (strict, so that a setting means one thing): an address is four decimal numbers
// 0..255 separated by '.', without leading zeros ("010" is refused: inet_aton would read it as
// octal), without spaces; a network is an address, '/', and a prefix length 0..32 without
// leading zeros, whose host bits are 0 ("192.168.1.0/24"; "192.168.1.5/24" is refused so that
// a typo does not silently widen or shift the list). An address alone is the /32 network.
//
// Addresses are uint32 in host byte order: a.b.c.d is a << 24 | b << 16 | c << 8 | d (for a
// sockaddr_in, ntohl(sin_addr.s_addr)).
//
// Plain data and pure functions; callable from any thread.
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>

#include "base/expected.hpp"

namespace gyrogate::config {

struct Ipv4Network {
  std::uint32_t address = 0;        // host byte order, host bits 0
  std::uint8_t prefix_length = 32;  // [0, 32]

  // True when `host` (host byte order) is inside the network.
  [[nodiscard]] bool contains(std::uint32_t host) const;

  friend bool operator==(const Ipv4Network&, const Ipv4Network&) = default;
};

// The address, or std::nullopt when `text` is not one (syntax above).
[[nodiscard]] std::optional<std::uint32_t> parse_ipv4_address(std::string_view text);

// The network "a.b.c.d" or "a.b.c.d/n". An Error has an empty `where` and a `what` that quotes
// the text and says what is wrong, e.g. "'10.0.0.1/8' has host bits set (the network is
// 10.0.0.0/8)".
[[nodiscard]] Expected<Ipv4Network> parse_ipv4_network(std::string_view text);

// "a.b.c.d" for an address.
[[nodiscard]] std::string ipv4_to_string(std::uint32_t address);
// "a.b.c.d/n" (always with the prefix length).
[[nodiscard]] std::string to_string(const Ipv4Network& network);

// True when `allow` is empty (no list: every client) or one of its networks contains `host`.
[[nodiscard]] bool ipv4_allowed(std::span<const Ipv4Network> allow, std::uint32_t host);

}  // namespace gyrogate::config
