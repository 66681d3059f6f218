#include "posix/errno_text.hpp"

#include <cstring>

namespace gyrogate::posix {

std::string describe_errno(int error_number) {
  const char* name = ::strerrorname_np(error_number);
  const char* text = ::strerrordesc_np(error_number);
  std::string out = text != nullptr ? text : "unknown error";
  out += " (";
  out += name != nullptr ? std::string(name) : "errno " + std::to_string(error_number);
  out += ")";
  return out;
}

}  // namespace gyrogate::posix
