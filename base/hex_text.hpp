// Hexadecimal text for messages and generated files: "0x" + upper-case digits, zero-padded to
// at least `min_digits` (CAN ids are written with 3, as 0x181). A negative value is written in
// decimal (it is no id). Pure; any thread.
#pragma once

#include <algorithm>
#include <array>
#include <charconv>
#include <cstdint>
#include <string>

namespace gyrogate {

[[nodiscard]] inline std::string format_hex(std::int64_t value, int min_digits = 1) {
  if (value < 0) return std::to_string(value);
  std::array<char, 24> buf{};
  const auto r = std::to_chars(buf.data(), buf.data() + buf.size(), value, 16);
  std::string digits(buf.data(), r.ptr);
  std::transform(digits.begin(), digits.end(), digits.begin(),
                 [](char c) { return (c >= 'a' && c <= 'f') ? static_cast<char>(c - 32) : c; });
  if (static_cast<int>(digits.size()) < min_digits) {
    digits.insert(0, static_cast<std::size_t>(min_digits) - digits.size(), '0');
  }
  return "0x" + digits;
}

}  // namespace gyrogate
