// TOML text -> a toml++ table, with the project's error format: a syntax error is an Error
// whose `where` is "SOURCE:LINE:COLUMN" (from 1). And the place of a node in that text, for the
// errors of the callers that interpret the table (turntable plans, simulation plans, profiles).
// Pure: the caller reads the file.
#pragma once

#include <string>
#include <string_view>

#include <toml++/toml.h>

#include "base/expected.hpp"

namespace gyrogate::calib {

[[nodiscard]] Expected<toml::table> parse_toml_document(std::string_view text,
                                                        std::string_view source);

// "SOURCE:LINE:COLUMN" of the node's first character; "SOURCE" when toml++ knows no position.
[[nodiscard]] std::string toml_place(const toml::node& node, std::string_view source);

}  // namespace gyrogate::calib
