#include "config/ipv4_network.hpp"

#include <algorithm>

namespace gyrogate::config {
namespace {

// A decimal number of 1 to `max_digits` digits, no leading zero, at most `max`.
std::optional<std::uint32_t> parse_number(std::string_view text, std::size_t max_digits,
                                          std::uint32_t max) {
  if (text.empty() || text.size() > max_digits) return std::nullopt;
  if (text.size() > 1 && text[0] == '0') return std::nullopt;
  std::uint32_t v = 0;
  for (const char c : text) {
    if (c < '0' || c > '9') return std::nullopt;
    v = v * 10 + static_cast<std::uint32_t>(c - '0');
  }
  if (v > max) return std::nullopt;
  return v;
}

std::uint32_t mask_of(std::uint8_t prefix_length) {
  return prefix_length == 0 ? 0U : ~std::uint32_t{0} << (32 - prefix_length);
}

}  // namespace

bool Ipv4Network::contains(std::uint32_t host) const {
  const std::uint32_t mask = mask_of(prefix_length);
  return (host & mask) == (address & mask);
}

std::optional<std::uint32_t> parse_ipv4_address(std::string_view text) {
  std::uint32_t address = 0;
  for (int part = 0; part < 4; ++part) {
    const std::size_t dot = text.find('.');
    const bool last = part == 3;
    if (last != (dot == std::string_view::npos)) return std::nullopt;
    const std::optional<std::uint32_t> n = parse_number(text.substr(0, dot), 3, 255);
    if (!n) return std::nullopt;
    address = (address << 8) | *n;
    text = last ? std::string_view() : text.substr(dot + 1);
  }
  return address;
}

Expected<Ipv4Network> parse_ipv4_network(std::string_view text) {
  const std::string quoted = "'" + std::string(text) + "'";
  const std::string syntax =
      quoted +
      " is not an IPv4 address or network (a.b.c.d or a.b.c.d/n: numbers 0 to 255 without "
      "leading zeros, n 0 to 32)";
  const std::size_t slash = text.find('/');
  const std::optional<std::uint32_t> address = parse_ipv4_address(text.substr(0, slash));
  if (!address) return Error{"", syntax};
  Ipv4Network n;
  n.address = *address;
  if (slash != std::string_view::npos) {
    const std::optional<std::uint32_t> prefix = parse_number(text.substr(slash + 1), 2, 32);
    if (!prefix) return Error{"", syntax};
    n.prefix_length = static_cast<std::uint8_t>(*prefix);
  }
  const std::uint32_t network = n.address & mask_of(n.prefix_length);
  if (network != n.address) {
    Ipv4Network fixed{network, n.prefix_length};
    return Error{"", quoted + " has host bits set (the network is " + to_string(fixed) + ")"};
  }
  return n;
}

std::string ipv4_to_string(std::uint32_t address) {
  return std::to_string(address >> 24) + "." + std::to_string((address >> 16) & 0xFF) + "." +
         std::to_string((address >> 8) & 0xFF) + "." + std::to_string(address & 0xFF);
}

std::string to_string(const Ipv4Network& network) {
  return ipv4_to_string(network.address) + "/" + std::to_string(network.prefix_length);
}

bool ipv4_allowed(std::span<const Ipv4Network> allow, std::uint32_t host) {
  return allow.empty() || std::any_of(allow.begin(), allow.end(),
                                      [host](const Ipv4Network& n) { return n.contains(host); });
}

}  // namespace gyrogate::config
