// Text for an errno value, for the messages of the gateway's device wrappers.
#pragma once

#include <string>

namespace gyrogate::posix {

// "No such file or directory (ENOENT)": the description and the symbolic name of `error_number`
// ("unknown error (errno 4242)" for a value the C library does not know). Thread-safe: uses no
// static buffer.
[[nodiscard]] std::string describe_errno(int error_number);

}  // namespace gyrogate::posix
