// The text of the settings' error messages, shared by the reader (config/settings_read.cpp) and
// the validation (config/settings_validate.cpp), so that both word a value, a range and a list
// of names alike: "0 is out of range [1, 4000000]", "0x7FF is out of range [0x000, 0x7FF]",
// "'often' is not one of every_sample, decimated, averaged, sync". Internal to config/.
//
// Pure functions; any thread.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>

#include "base/hex_text.hpp"
#include "config/settings.hpp"

namespace gyrogate::config {

// An id or a bit mask as the messages write it: "0x181" (at least 3 digits).
[[nodiscard]] inline std::string message_hex(std::int64_t v) { return format_hex(v, 3); }

// "[1, 4000000]", or "[0x000, 0x7FF]" with as_hex.
[[nodiscard]] std::string range_text(const IntRange& range, bool as_hex);

// "<value> is out of range <range>".
[[nodiscard]] std::string out_of_range(std::int64_t value, const IntRange& range, bool as_hex);

// "<path>[<i>]": the key of an array element.
[[nodiscard]] std::string index_key(const std::string& path, std::size_t i);

// The names, comma-separated: "none, even, odd".
[[nodiscard]] std::string names_of(std::span<const std::string_view> names);

// The names (to_string()) of `all`, comma-separated.
template <typename Enum, std::size_t N>
[[nodiscard]] std::string names_of(const std::array<Enum, N>& all) {
  std::string out;
  for (const Enum e : all) {
    if (!out.empty()) out += ", ";
    out += std::string(to_string(e));
  }
  return out;
}

}  // namespace gyrogate::config
