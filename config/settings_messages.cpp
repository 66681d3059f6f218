#include "config/settings_messages.hpp"

namespace gyrogate::config {

std::string range_text(const IntRange& range, bool as_hex) {
  if (as_hex) return "[" + message_hex(range.min) + ", " + message_hex(range.max) + "]";
  return "[" + std::to_string(range.min) + ", " + std::to_string(range.max) + "]";
}

std::string out_of_range(std::int64_t value, const IntRange& range, bool as_hex) {
  return (as_hex ? message_hex(value) : std::to_string(value)) + " is out of range " +
         range_text(range, as_hex);
}

std::string index_key(const std::string& path, std::size_t i) {
  return path + "[" + std::to_string(i) + "]";
}

std::string names_of(std::span<const std::string_view> names) {
  std::string out;
  for (const std::string_view n : names) {
    if (!out.empty()) out += ", ";
    out += std::string(n);
  }
  return out;
}

}  // namespace gyrogate::config
